#include "reports/history_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "base/median.hpp"
#include "base/search_outcome.hpp"
#include "model/instance.hpp"
#include "reports/report_figures.hpp"

namespace multigoal {

namespace {

using RowKey = std::tuple<std::string, std::string, std::optional<std::uint64_t>>;

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string seed_text(const std::optional<std::uint64_t>& seed) { return seed ? std::to_string(*seed) : ""; }

bool stopped_by_time_limit(const nlohmann::json& r) {
  if (!r.is_object()) return false;
  if (r.value("search_outcome", "") == to_string(SearchOutcome::TimeLimit)) return true;
  // Results recorded before search_outcome existed said it in their own words.
  if (r.value("termination", "") == "time limit") return true;
  const auto ls = r.find("local_search");
  return ls != r.end() && ls->is_object() && ls->value("stop_reason", "") == "time limit";
}

}  // namespace

bool stopped_by_time_limit(const std::string& result_json) {
  if (result_json.empty()) return false;
  return stopped_by_time_limit(nlohmann::json::parse(result_json, nullptr, false));
}

namespace {

// The fingerprint a recorded result carries, or that of the instance it embeds (results
// recorded before fingerprints existed); empty when neither can be read.
std::string fingerprint_of(const nlohmann::json& r) {
  if (!r.is_object()) return "";
  if (r.contains("instance_fingerprint") && r["instance_fingerprint"].is_string())
    return r["instance_fingerprint"].get<std::string>();
  if (!r.contains("instance")) return "";
  try {
    return instance_fingerprint(instance_from_json(r["instance"]));
  } catch (const InputError&) {
    return "";
  }
}

std::string cell_text(const HistoryCell& c) {
  if (!c.present) return "";
  const std::string time = c.time_s ? format("%.2f s", *c.time_s) : "";
  // An energy whose mesh was not refined to tolerance says so: it is not to be compared.
  if (c.energy)
    return format("%.6f", *c.energy) + (c.status.find("inaccurate") != std::string::npos ? " (inaccurate)" : "") +
           (c.time_limited ? " (limit)" : "") + " / " + time;
  return c.status + (time.empty() ? "" : " / " + time);
}

std::string run_heading(const RunRecord& r) {
  return "run " + std::to_string(r.id) + " (" + r.started_at.substr(0, 10) + ", " + r.commit.substr(0, 7) +
         (r.commit.size() > 40 ? "-dirty" : "") + ")";
}

// One task, one run pair.
struct CellComparison {
  std::vector<Regression> regressions;
  std::string note;  // why (part of) the comparison was not made
  std::optional<double> energy_above, time_above;  // HistoryCell::energy_flag_above, time_flag_above_s
};

CellComparison compare(const HistoryCell& previous, const HistoryCell& latest, std::optional<double> noise,
                       std::optional<double> run_sigma, const HistoryThresholds& t) {
  CellComparison c;
  std::vector<Regression>& out = c.regressions;
  if (!previous.present || !latest.present) return c;
  if (!previous.fingerprint.empty() && !latest.fingerprint.empty() && previous.fingerprint != latest.fingerprint) {
    c.note = "not compared: the instance changed between the runs (fingerprint " + previous.fingerprint.substr(0, 8) +
             " -> " + latest.fingerprint.substr(0, 8) + ")";
    return c;
  }
  if (previous.energy && !latest.energy) {
    out.push_back({"failed", *previous.energy, 0.0,
                   "solved -> " + latest.status + " (was " + format("%.6f", *previous.energy) + ")"});
    return c;
  }
  if (!previous.energy || !latest.energy) return c;
  c.energy_above = *previous.energy * (1.0 + t.energy_relative);
  const bool cpu_known = previous.cpu_s && latest.cpu_s;
  // A search stopped by its time limit that got markedly less CPU in that time (a loaded
  // machine) searched less: its energy is not comparable.
  const bool starved = (previous.time_limited || latest.time_limited) && cpu_known &&
                       *latest.cpu_s < *previous.cpu_s * (1.0 - t.time_relative);
  if (starved && *latest.energy > *c.energy_above)
    c.note = "energy not compared: stopped at the time limit with less CPU (" + format("%.2f", *previous.cpu_s) +
             " s -> " + format("%.2f", *latest.cpu_s) + " s)";
  else if (*latest.energy > *c.energy_above)
    out.push_back({"energy", *previous.energy, *latest.energy,
                   "energy " + format("%+.2f%%", 100.0 * (*latest.energy / *previous.energy - 1.0)) + " (" +
                       format("%.6f", *previous.energy) + " -> " + format("%.6f", *latest.energy) + ")" +
                       (previous.time_limited || latest.time_limited ? ", at the time limit: load-dependent" : "")});
  if (previous.node != latest.node) {  // another machine: times are not comparable
    c.note += (c.note.empty() ? "" : "; ") + ("time not compared: ran on " + previous.node + ", now on " + latest.node);
    return c;
  }
  const double allowed = std::max({t.time_relative, noise ? t.spread_factor * *noise : 0.0,
                                   run_sigma ? std::exp(t.spread_factor * *run_sigma) - 1.0 : 0.0});
  auto slower = [&](double before, double now) { return now > before * (1.0 + allowed) && now - before > t.time_floor_s; };
  if (previous.time_s) c.time_above = std::max(*previous.time_s * (1.0 + allowed), *previous.time_s + t.time_floor_s);
  if (previous.time_s && latest.time_s && slower(*previous.time_s, *latest.time_s) &&
      (!cpu_known || slower(*previous.cpu_s, *latest.cpu_s)))
    out.push_back({"time", *previous.time_s, *latest.time_s,
                   "time " + format("%+.0f%%", 100.0 * (*latest.time_s / *previous.time_s - 1.0)) + " (" +
                       format("%.2f", *previous.time_s) + " s -> " + format("%.2f", *latest.time_s) + " s" +
                       (cpu_known ? "; CPU " + format("%.2f", *previous.cpu_s) + " s -> " +
                                        format("%.2f", *latest.cpu_s) + " s"
                                  : "") +
                       "; allowed " + format("%.0f%%", 100.0 * allowed) + ")"});
  return c;
}

// (max - min) / median of `v`, when it has at least `least` values.
std::optional<double> relative_spread(const std::vector<double>& v, std::size_t least) {
  if (v.size() < least || v.size() < 2) return std::nullopt;
  const double m = median(v);
  if (!(m > 0)) return std::nullopt;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return (*hi - *lo) / m;
}

// The largest spread the task of `row` has shown: in the repeats of the window's last two
// runs, and across the window's earlier runs on the node of its last.
std::optional<double> task_noise(const HistoryRow& row, const std::vector<std::size_t>& window) {
  std::optional<double> noise;
  auto take = [&noise](std::optional<double> s) {
    if (s && (!noise || *s > *noise)) noise = s;
  };
  const std::size_t n = window.size();
  for (std::size_t k = n >= 2 ? n - 2 : 0; k < n; ++k) take(relative_spread(row.cells[window[k]].time_samples, 2));
  const HistoryCell& last = row.cells[window.back()];
  std::vector<double> earlier;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const HistoryCell& c = row.cells[window[k]];
    if (c.present && c.time_s && c.node == last.node) earlier.push_back(*c.time_s);
  }
  take(relative_spread(earlier, 3));
  return noise;
}

struct RunNoise {
  int tasks = 0;
  std::optional<double> drift, sigma, cpu_drift;
  std::optional<Regression> regression;
};

// The drift and noise of run column `b` against column `a` (HistoryData::run_*).
RunNoise measure_run_noise(const std::vector<HistoryRow>& rows, std::size_t a_col, std::size_t b_col,
                           const HistoryThresholds& t) {
  RunNoise r;
  std::vector<double> logs, cpu_logs;
  for (const auto& row : rows) {
    const HistoryCell& a = row.cells[a_col];
    const HistoryCell& b = row.cells[b_col];
    if (!a.present || !b.present || !a.energy || !b.energy || a.time_limited || b.time_limited || a.node != b.node)
      continue;
    if (!a.time_s || !b.time_s || !(*a.time_s >= t.time_floor_s) || !(*b.time_s > 0)) continue;
    logs.push_back(std::log(*b.time_s / *a.time_s));
    if (a.cpu_s && b.cpu_s && *a.cpu_s > 0 && *b.cpu_s > 0) cpu_logs.push_back(std::log(*b.cpu_s / *a.cpu_s));
  }
  r.tasks = static_cast<int>(logs.size());
  if (r.tasks < kRunNoiseTasks) return r;
  const double m = median(logs);
  std::vector<double> deviations;
  for (double x : logs) deviations.push_back(std::abs(x - m));
  r.drift = std::exp(m);
  r.sigma = 1.4826 * median(deviations);
  // As for one task: longer waits on a loaded machine, with the same CPU time, are not a
  // slower build.
  if (static_cast<int>(cpu_logs.size()) * 2 >= r.tasks) r.cpu_drift = std::exp(median(cpu_logs));
  if (*r.drift > 1.0 + t.time_relative && (!r.cpu_drift || *r.cpu_drift > 1.0 + t.time_relative))
    r.regression = Regression{"run", 1.0, *r.drift,
                              "the whole run is " + format("%.0f%%", 100.0 * (*r.drift - 1.0)) +
                                  " slower (median time ratio over " + std::to_string(r.tasks) +
                                  " tasks): a slower machine, or a change that slows everything"};
  return r;
}

// The window's last run against the one before it, every row: the flags go into the last
// run's cells; the noise figures, and for the latest run also the rows' regressions,
// into `d`. Returns the number of flags (the run's own included).
int flag_window(HistoryData& d, const std::vector<std::size_t>& window, bool latest) {
  const std::size_t a = window[window.size() - 2], b = window.back();
  const RunNoise run = measure_run_noise(d.rows, a, b, d.thresholds);
  int flags = run.regression ? 1 : 0;
  for (auto& row : d.rows) {
    const std::optional<double> noise = task_noise(row, window);
    CellComparison c = compare(row.cells[a], row.cells[b], noise, run.sigma, d.thresholds);
    HistoryCell& cell = row.cells[b];
    cell.energy_flag_above = c.energy_above;
    cell.time_flag_above_s = c.time_above;
    cell.flags = c.regressions;
    flags += static_cast<int>(c.regressions.size());
    if (latest) {
      row.noise = noise;
      row.regressions = std::move(c.regressions);
      row.note = std::move(c.note);
    }
  }
  if (latest) {
    d.run_noise_tasks = run.tasks;
    d.run_drift = run.drift;
    d.run_sigma = run.sigma;
    d.run_cpu_drift = run.cpu_drift;
    d.run_regression = run.regression;
    d.regressions = flags;
  }
  return flags;
}

// One cell per run column: task `t` into column `k` of `rows` (each row has `columns` cells).
void add_task(std::map<RowKey, HistoryRow>& rows, std::size_t k, std::size_t columns, const TaskRecord& t) {
  HistoryRow& row = rows[{t.instance, t.method, t.seed}];
  if (row.cells.empty()) {
    row.instance = t.instance;
    row.method = t.method;
    row.seed = t.seed;
    row.cells.resize(columns);
  }
  HistoryCell& c = row.cells[k];
  c.present = true;
  c.status = t.status;
  c.energy = t.energy;
  c.time_s = t.wall_time_s ? t.wall_time_s : std::optional<double>(t.process_time_s);
  // Parsed once: the time-limit mark and the fingerprint both come from it.
  const nlohmann::json recorded =
      t.result_json.empty() ? nlohmann::json() : nlohmann::json::parse(t.result_json, nullptr, false);
  c.time_limited = stopped_by_time_limit(recorded);
  c.node = t.node;
  c.cpu_s = t.cpu_time_s;
  c.time_samples = t.time_samples;
  c.fingerprint = fingerprint_of(recorded);
}

}  // namespace

const OptionTable<HistoryThresholds>& history_threshold_option_table() {
  using namespace option_range;
  using O = HistoryThresholds;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("energy_relative", "--energy-threshold", &O::energy_relative, closed(0, 1e6),
                  "With --db: relative energy increase flagged as a regression")
          .number("time_relative", "--time-threshold", &O::time_relative, closed(0, 1e6),
                  "With --db: relative time increase flagged as a regression (with --time-floor)")
          .number("time_floor_s", "--time-floor", &O::time_floor_s, closed(0, 1e6),
                  "With --db: least time increase flagged as a regression [s]")
          .number("spread_factor", "--spread-factor", &O::spread_factor, closed(0, 1e6),
                  "With --db: a task's time threshold is at least this many times its measured relative spread");
  return table;
}

void HistoryThresholds::validate() const { history_threshold_option_table().validate(*this); }

HistoryData build_history(const BenchHistory& history, const std::string& suite, const HistoryThresholds& thresholds,
                          const HistoryView& view) {
  HistoryData d;
  d.thresholds = thresholds;
  const std::vector<RunRecord> all = history.runs();
  if (all.empty()) throw InputError("--db: the history has no runs yet (run multigoal bench first)");
  for (const auto& r : all)
    if (std::find(d.suites.begin(), d.suites.end(), r.suite) == d.suites.end()) d.suites.push_back(r.suite);
  d.suite = suite.empty() ? all.back().suite : suite;
  for (const auto& r : all)
    if (r.suite == d.suite) d.runs.push_back(r);
  if (d.runs.empty()) {
    std::string known;
    for (const auto& s : d.suites) known += (known.empty() ? "" : ", ") + s;
    throw InputError("--suite: no run of suite '" + d.suite + "' in the history (it has: " + known + ")");
  }
  // A comparison of the first run drawn reads the runs before it: load them as well.
  const int drawn = std::max({view.last, view.plot_runs, 1});
  const int loaded = drawn + kHistoryWindow - 1;
  if (static_cast<int>(d.runs.size()) > loaded) d.runs.erase(d.runs.begin(), d.runs.end() - loaded);

  std::map<RowKey, HistoryRow> rows;
  for (std::size_t k = 0; k < d.runs.size(); ++k)
    for (const TaskRecord& t : history.tasks(d.runs[k].id)) add_task(rows, k, d.runs.size(), t);
  for (auto& [key, row] : rows) d.rows.push_back(std::move(row));
  d.run_flags.assign(d.runs.size(), 0);
  for (std::size_t k = 1; k < d.runs.size(); ++k) {
    std::vector<std::size_t> window;
    for (std::size_t j = k + 1 > kHistoryWindow ? k + 1 - kHistoryWindow : 0; j <= k; ++j) window.push_back(j);
    d.run_flags[k] = flag_window(d, window, k + 1 == d.runs.size());
  }
  // Drop the runs loaded only for their comparisons' windows.
  const std::size_t extra = d.runs.size() > static_cast<std::size_t>(drawn) ? d.runs.size() - drawn : 0;
  if (extra > 0) {
    d.runs.erase(d.runs.begin(), d.runs.begin() + extra);
    d.run_flags.erase(d.run_flags.begin(), d.run_flags.begin() + extra);
    for (auto& row : d.rows) row.cells.erase(row.cells.begin(), row.cells.begin() + extra);
    d.rows.erase(std::remove_if(d.rows.begin(), d.rows.end(),
                                [](const HistoryRow& r) {
                                  return std::none_of(r.cells.begin(), r.cells.end(),
                                                      [](const HistoryCell& c) { return c.present; });
                                }),
                 d.rows.end());
  }
  d.latest = d.runs.back().id;
  d.previous = d.runs.size() >= 2 ? d.runs[d.runs.size() - 2].id : 0;
  d.table_runs = std::max(1, view.last);
  return d;
}

int flagged_runs(const HistoryRow& row) {
  return static_cast<int>(
      std::count_if(row.cells.begin(), row.cells.end(), [](const HistoryCell& c) { return !c.flags.empty(); }));
}

RunRecord select_run(const BenchHistory& history, const std::string& selector, const std::string& suite,
                     const std::string& what) {
  std::vector<RunRecord> runs = history.runs(suite);
  const std::string of = suite.empty() ? "" : " of suite '" + suite + "'";
  if (runs.empty()) throw InputError(what + ": the history has no runs" + of);
  auto ids = [&runs] {
    return " (runs " + std::to_string(runs.front().id) + " to " + std::to_string(runs.back().id) + ")";
  };
  if (selector == "latest") return runs.back();
  if (selector == "previous") {
    if (runs.size() < 2) throw InputError(what + ": 'previous': the history has one run only" + of);
    return runs[runs.size() - 2];
  }
  const bool digits = !selector.empty() && std::all_of(selector.begin(), selector.end(), [](char c) {
    return c >= '0' && c <= '9';
  });
  if (digits) {
    for (const auto& r : runs)
      if (std::to_string(r.id) == selector) return r;
    throw InputError(what + ": no run " + selector + of + ids() + "; a commit of digits only is commit:" + selector);
  }
  const bool date = selector.size() == 10 && selector[4] == '-' && selector[7] == '-' &&
                    std::all_of(selector.begin(), selector.end(), [](char c) { return c == '-' || (c >= '0' && c <= '9'); });
  if (date) {
    for (auto it = runs.rbegin(); it != runs.rend(); ++it)
      if (it->started_at.compare(0, 10, selector) == 0) return *it;
    throw InputError(what + ": no run" + of + " started on " + selector + " (the first started " +
                     runs.front().started_at + ", the last " + runs.back().started_at + ")");
  }
  const std::string prefix = selector.rfind("commit:", 0) == 0 ? selector.substr(7) : selector;
  if (prefix.size() < 4)
    throw InputError(what + ": '" + selector + "' is not a run: give latest, previous, a run id, a date YYYY-MM-DD "
                     "or a commit prefix of 4 or more characters");
  for (auto it = runs.rbegin(); it != runs.rend(); ++it)
    if (it->commit.compare(0, prefix.size(), prefix) == 0) return *it;
  throw InputError(what + ": no run" + of + " of a commit starting " + prefix + ids());
}

HistoryData compare_runs(const BenchHistory& base_history, const RunRecord& base, const BenchHistory& history,
                         const RunRecord& latest, const HistoryThresholds& thresholds) {
  if (base.suite != latest.suite)
    throw InputError("bench compare: run " + std::to_string(base.id) + " is of suite '" + base.suite + "', run " +
                     std::to_string(latest.id) + " of suite '" + latest.suite + "': only runs of one suite compare");
  HistoryData d;
  d.thresholds = thresholds;
  d.suite = latest.suite;
  d.suites = {latest.suite};
  const bool same_history = &base_history == &history;
  if (same_history && base.id == latest.id)
    throw InputError("bench compare: BASE and RUN are both run " + std::to_string(base.id) + " (compare two runs)");
  // The window: the runs of `history` before the latest (the base left out), then the two.
  std::vector<const BenchHistory*> sources;
  for (const auto& r : history.runs(latest.suite))
    if (r.id < latest.id && !(same_history && r.id == base.id)) d.runs.push_back(r);
  if (d.runs.size() > kHistoryWindow - 2) d.runs.erase(d.runs.begin(), d.runs.end() - (kHistoryWindow - 2));
  sources.assign(d.runs.size(), &history);
  d.runs.push_back(base), sources.push_back(&base_history);
  d.runs.push_back(latest), sources.push_back(&history);

  std::map<RowKey, HistoryRow> rows;
  for (std::size_t k = 0; k < d.runs.size(); ++k)
    for (const TaskRecord& t : sources[k]->tasks(d.runs[k].id)) add_task(rows, k, d.runs.size(), t);
  for (auto& [key, row] : rows) d.rows.push_back(std::move(row));
  std::vector<std::size_t> window(d.runs.size());
  for (std::size_t k = 0; k < window.size(); ++k) window[k] = k;
  d.run_flags.assign(d.runs.size(), 0);
  d.run_flags.back() = flag_window(d, window, true);
  d.latest = latest.id;
  d.previous = base.id;
  d.table_runs = 2;
  return d;
}

std::vector<MethodTrend> method_trends(const HistoryData& d) {
  // The best energy of each instance (name and fingerprint), over every run shown.
  std::map<std::pair<std::string, std::string>, double> best;
  for (const auto& row : d.rows)
    for (const auto& c : row.cells)
      if (c.present && c.energy && c.status.find("inaccurate") == std::string::npos) {
        auto [it, fresh] = best.emplace(std::make_pair(row.instance, c.fingerprint), *c.energy);
        if (!fresh) it->second = std::min(it->second, *c.energy);
      }
  std::map<std::string, MethodTrend> trends;
  std::map<std::string, std::vector<double>> log_sums;
  for (const auto& row : d.rows) {
    MethodTrend& m = trends[row.method];
    if (m.method.empty()) {
      m.method = row.method;
      m.sgm_time_s.assign(d.runs.size(), std::nullopt);
      m.at_best.assign(d.runs.size(), 0);
      m.tasks.assign(d.runs.size(), 0);
      log_sums[row.method].assign(d.runs.size(), 0.0);
    }
    for (std::size_t k = 0; k < row.cells.size(); ++k) {
      const HistoryCell& c = row.cells[k];
      if (!c.present) continue;
      ++m.tasks[k];
      if (c.time_s) log_sums[row.method][k] += std::log(*c.time_s + 1.0);
      const auto b = best.find({row.instance, c.fingerprint});
      if (c.energy && b != best.end() && *c.energy <= b->second * (1.0 + 1e-6)) ++m.at_best[k];
    }
  }
  std::vector<MethodTrend> out;
  for (auto& [name, m] : trends) {
    for (std::size_t k = 0; k < d.runs.size(); ++k)
      if (m.tasks[k] > 0) m.sgm_time_s[k] = std::exp(log_sums[name][k] / m.tasks[k]) - 1.0;
    out.push_back(std::move(m));
  }
  return out;
}

namespace {

std::string task_title(const HistoryRow& row) {
  return row.instance + " / " + row.method + (row.seed ? " / seed " + std::to_string(*row.seed) : "");
}

}  // namespace

ReportSection history_section(const HistoryData& d, const Figure* method_figure, const std::vector<Figure>& task_figures) {
  ReportSection s;
  s.id = "history";
  s.title = "Benchmark history: suite " + d.suite;
  const HistoryThresholds& t = d.thresholds;
  const std::string rule =
      "Each cell: energy / time of one task (time: the method's wall time, else the process time; a status "
      "instead of the energy when there is no solution; \"(limit)\": the search stopped at its time limit, so the "
      "energy depends on the machine's speed and load). Flags compare a run with the one before it: "
      "energy worse by more than " + format("%g%%", 100 * t.energy_relative) + ", time slower by more than " +
      format("%g%%", 100 * t.time_relative) + " (or " + format("%g", t.spread_factor) +
      " times the task's noise, when larger: the relative spread of its timing repeats, or of its times over three "
      "or more earlier runs on the same node) and by more than " + format("%g s", t.time_floor_s) +
      " (both solved, same node; and CPU time by as much, when both runs measured it), or solved before and not now. "
      "An energy of a search stopped at its time limit is not compared when it got less CPU by that fraction. Tasks missing from either run are not compared.";
  const std::string verdict =
      d.previous == 0 ? "Only one run of this suite: nothing to compare yet."
      : d.regressions == 0
          ? "No regression in run " + std::to_string(d.latest) + " against run " + std::to_string(d.previous) + "."
          : std::to_string(d.regressions) + " regression(s) in run " + std::to_string(d.latest) + " against run " +
                std::to_string(d.previous) + ".";

  std::string noise;
  if (d.run_sigma)
    noise = "Run-to-run time noise of this pair: " + format("%.3f", *d.run_sigma) + " (robust standard deviation of " +
            "log(t_latest / t_previous) over " + std::to_string(d.run_noise_tasks) + " tasks), median ratio " +
            format("%.3f", *d.run_drift) + (d.run_cpu_drift ? " (CPU time " + format("%.3f", *d.run_cpu_drift) + ")" : "") +
            ": time flags need more than +" +
            format("%.0f%%", 100 * std::max(t.time_relative, std::exp(t.spread_factor * *d.run_sigma) - 1)) + "." +
            (d.run_regression ? " " + d.run_regression->text + "." : "");
  else if (d.previous)
    noise = "Too few comparable tasks (" + std::to_string(d.run_noise_tasks) + ", fewer than " +
            std::to_string(kRunNoiseTasks) + ") to measure the run-to-run noise.";

  std::ostringstream h, m;
  // 1. The latest run's flags.
  h << "<p" << (d.regressions ? " class=\"note\"" : "") << "><strong>" << html_escape(verdict) << "</strong></p>\n";
  m << (d.regressions ? "**" + verdict + "**" : verdict) << "\n\n";
  if (d.regressions > 0) {
    h << "<table class=\"flags\">\n<thead><tr><th>instance</th><th>method</th><th class=\"num\">seed</th>"
         "<th>flag</th></tr></thead>\n<tbody>\n";
    m << "| instance | method | seed | flag |\n|---|---|---:|---|\n";
    if (d.run_regression) {
      h << "<tr><td colspan=\"3\">the whole run</td><td class=\"bad\">" << html_escape(d.run_regression->text)
        << "</td></tr>\n";
      m << "| the whole run | | | " << md_escape(d.run_regression->text) << " |\n";
    }
    for (const auto& row : d.rows)
      for (const auto& r : row.regressions) {
        h << "<tr><td>" << html_escape(row.instance) << "</td><td>" << html_escape(row.method)
          << "</td><td class=\"num\">" << seed_text(row.seed) << "</td><td class=\"bad\">" << html_escape(r.text)
          << "</td></tr>\n";
        m << "| " << md_escape(row.instance) << " | " << md_escape(row.method) << " | " << seed_text(row.seed) << " | "
          << md_escape(r.text) << " |\n";
      }
    h << "</tbody>\n</table>\n";
    m << '\n';
  }
  if (!noise.empty()) {
    h << "<p class=\"small\">" << html_escape(noise) << "</p>\n";
    m << noise << "\n\n";
  }

  // 2. The trends.
  const bool any_task_figure = std::any_of(task_figures.begin(), task_figures.end(),
                                           [](const Figure& f) { return !f.name.empty(); });
  if (method_figure || any_task_figure) {
    const std::string about =
        "Trends over the " + std::to_string(d.runs.size()) + " runs shown (x axis: run id, with its commit and date). "
        "Per method: the shifted geometric mean of the tasks' times (shift 1 s) and how many tasks reached the best "
        "energy any run found for their instance; a red bar marks a run with flags. Per task: energy and time; red "
        "points are flagged runs, the dashed line is where a flag begins (the previous run's value plus the allowed "
        "margin: the noise band of the rule below).";
    h << "<h3 id=\"history-trends\">Trends</h3>\n<p class=\"small\">" << html_escape(about) << "</p>\n";
    m << "### Trends\n\n" << about << "\n\n";
    if (method_figure) {
      h << html_figure(*method_figure, "trend", "Per method, per run");
      m << md_figure(*method_figure, "per method, per run");
    }
    // Flagged tasks first and open; the rest folded.
    std::vector<std::size_t> flagged, quiet;
    for (std::size_t i = 0; i < d.rows.size() && i < task_figures.size(); ++i)
      if (!task_figures[i].name.empty()) (flagged_runs(d.rows[i]) > 0 ? flagged : quiet).push_back(i);
    for (std::size_t i : flagged) {
      h << html_figure(task_figures[i], "trend", task_title(d.rows[i]));
      m << md_figure(task_figures[i], task_title(d.rows[i]));
    }
    if (!quiet.empty()) {
      h << "<details><summary>" << quiet.size() << " task" << (quiet.size() == 1 ? "" : "s")
        << " without a flag in the runs shown</summary>\n";
      for (std::size_t i : quiet) {
        h << html_figure(task_figures[i], "trend", task_title(d.rows[i]));
        m << md_figure(task_figures[i], task_title(d.rows[i]));
      }
      h << "</details>\n";
    }
  }

  // 3. The tables, the last table_runs runs.
  const std::size_t first = d.runs.size() > static_cast<std::size_t>(d.table_runs) ? d.runs.size() - d.table_runs : 0;
  const std::string folded = first == 0 ? "" : " (the " + std::to_string(first) +
                                                   " earlier runs shown in the plots: history.csv)";
  h << "<h3 id=\"history-runs\">Runs</h3>\n";
  m << "### Runs\n\n";
  if (!folded.empty()) {
    h << "<p class=\"small\">The last " << d.table_runs << " runs" << html_escape(folded) << ".</p>\n";
    m << "The last " << d.table_runs << " runs" << folded << ".\n\n";
  }
  h << "<table>\n<thead><tr><th>run</th><th>started</th><th>ended</th><th>state</th><th>commit</th><th>machine</th>"
       "<th class=\"num\">cores</th><th class=\"num\">jobs</th><th class=\"num\">tasks</th>"
       "<th class=\"num\">flags</th></tr></thead>\n<tbody>\n";
  m << "| run | started | ended | state | commit | machine | cores | jobs | tasks | flags |\n"
       "|---:|---|---|---|---|---|---:|---:|---:|---:|\n";
  for (std::size_t k = first; k < d.runs.size(); ++k) {
    const RunRecord& r = d.runs[k];
    const std::string tasks = std::to_string(r.tasks_recorded) + " of " + std::to_string(r.tasks_total);
    const int flags = k < d.run_flags.size() ? d.run_flags[k] : 0;
    h << "<tr><td class=\"num\">" << r.id << "</td><td>" << html_escape(r.started_at) << "</td><td>"
      << html_escape(r.ended_at) << "</td><td>" << html_escape(r.state) << "</td><td class=\"order\">"
      << html_escape(r.commit) << "</td><td>" << html_escape(r.machine) << "</td><td class=\"num\">" << r.cores
      << "</td><td class=\"num\">" << r.jobs << "</td><td class=\"num\">" << tasks << "</td><td class=\"num"
      << (flags ? " bad" : "") << "\">" << flags << "</td></tr>\n";
    m << "| " << r.id << " | " << r.started_at << " | " << r.ended_at << " | " << r.state << " | "
      << md_escape(r.commit) << " | " << md_escape(r.machine) << " | " << r.cores << " | " << r.jobs << " | " << tasks
      << " | " << flags << " |\n";
  }
  h << "</tbody>\n</table>\n";
  m << '\n';

  h << "<h3 id=\"history-tasks\">Tasks</h3>\n";
  m << "### Tasks\n\n";
  h << "<table class=\"results\">\n<thead><tr><th>instance</th><th>method</th><th class=\"num\">seed</th>";
  m << "| instance | method | seed |";
  for (std::size_t k = first; k < d.runs.size(); ++k) {
    h << "<th class=\"num\">" << html_escape(run_heading(d.runs[k])) << "</th>";
    m << ' ' << md_escape(run_heading(d.runs[k])) << " |";
  }
  h << "<th>flags</th></tr></thead>\n<tbody>\n";
  m << " flags |\n|---|---|---:|";
  for (std::size_t k = first; k < d.runs.size(); ++k) m << "---:|";
  m << "---|\n";
  for (const auto& row : d.rows) {
    std::string flags;
    for (const auto& r : row.regressions) flags += (flags.empty() ? "" : "; ") + r.text;
    const std::string note = row.note;
    h << "<tr><td>" << html_escape(row.instance) << "</td><td>" << html_escape(row.method) << "</td><td class=\"num\">"
      << seed_text(row.seed) << "</td>";
    m << "| " << md_escape(row.instance) << " | " << md_escape(row.method) << " | " << seed_text(row.seed) << " |";
    for (std::size_t k = first; k < row.cells.size(); ++k) {
      const HistoryCell& c = row.cells[k];
      const bool bad = (c.present && !c.energy) || !c.flags.empty();
      h << "<td class=\"num" << (bad ? " bad" : "") << "\">" << html_escape(cell_text(c)) << "</td>";
      m << ' ' << md_escape(cell_text(c)) << " |";
    }
    h << "<td" << (flags.empty() ? "" : " class=\"bad\"") << ">" << html_escape(flags)
      << (note.empty() ? "" : (flags.empty() ? "" : "; ") + html_escape(note)) << "</td></tr>\n";
    m << ' ' << md_escape(flags.empty() ? "" : "**" + flags + "**") << md_escape(note.empty() ? "" : (flags.empty() ? "" : "; ") + note)
      << " |\n";
  }
  h << "</tbody>\n</table>\n<p class=\"small\">" << html_escape(rule) << "</p>\n";
  m << '\n' << rule << "\n\n";
  s.html = h.str();
  s.markdown = m.str();
  return s;
}

std::string comparison_summary(const HistoryData& d, const std::string& prefix) {
  if (d.previous == 0) return prefix + "one run only, nothing to compare\n";
  std::ostringstream o;
  o << prefix << "run " << d.latest << " against run " << d.previous << ": " << d.regressions << " regression(s)\n";
  const HistoryThresholds& t = d.thresholds;
  if (d.run_sigma)
    o << prefix << "run-to-run time noise " << format("%.3f", *d.run_sigma) << " (log sd over " << d.run_noise_tasks
      << " tasks), median time ratio " << format("%.3f", *d.run_drift) << " (CPU "
      << (d.run_cpu_drift ? format("%.3f", *d.run_cpu_drift) : "not measured") << "): time flags need more than +"
      << format("%.0f%%", 100 * std::max(t.time_relative, std::exp(t.spread_factor * *d.run_sigma) - 1)) << '\n';
  if (d.run_regression) o << "  REGRESSION " << d.run_regression->text << '\n';
  for (const auto& row : d.rows)
    for (const auto& r : row.regressions)
      o << "  REGRESSION " << row.instance << " " << row.method << (row.seed ? " seed=" + std::to_string(*row.seed) : "")
        << ": " << r.text << '\n';
  return o.str();
}

std::string history_csv(const HistoryData& d) {
  std::ostringstream o;
  o << "instance,method,seed,run_id,started_at,commit,status,energy,time_s,flags\n";
  for (const auto& row : d.rows)
    for (std::size_t k = 0; k < row.cells.size(); ++k) {
      const HistoryCell& c = row.cells[k];
      if (!c.present) continue;
      std::string flags;
      if (k + 1 == row.cells.size())
        for (const auto& r : row.regressions) flags += (flags.empty() ? "" : "; ") + r.text;
      o << csv_field(row.instance) << ',' << csv_field(row.method) << ',' << seed_text(row.seed) << ',' << d.runs[k].id << ','
        << d.runs[k].started_at << ',' << csv_field(d.runs[k].commit) << ',' << c.status << ','
        << (c.energy ? format("%.9g", *c.energy) : "") << ',' << (c.time_s ? format("%.4f", *c.time_s) : "") << ','
        << csv_field(flags) << '\n';
    }
  return o.str();
}

}  // namespace multigoal
