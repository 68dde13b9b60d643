#include "history_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "instance.hpp"
#include "search_outcome.hpp"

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

// `note` says why a comparison was not made.
std::vector<Regression> compare(const HistoryCell& previous, const HistoryCell& latest, std::optional<double> noise,
                                std::optional<double> run_sigma, const HistoryThresholds& t, std::string& note) {
  std::vector<Regression> out;
  if (!previous.present || !latest.present) return out;
  if (!previous.fingerprint.empty() && !latest.fingerprint.empty() && previous.fingerprint != latest.fingerprint) {
    note = "not compared: the instance changed between the runs (fingerprint " + previous.fingerprint.substr(0, 8) +
           " -> " + latest.fingerprint.substr(0, 8) + ")";
    return out;
  }
  if (previous.energy && !latest.energy) {
    out.push_back({"failed", *previous.energy, 0.0,
                   "solved -> " + latest.status + " (was " + format("%.6f", *previous.energy) + ")"});
    return out;
  }
  if (!previous.energy || !latest.energy) return out;
  const bool cpu_known = previous.cpu_s && latest.cpu_s;
  // A search stopped by its time limit that got markedly less CPU in that time (a loaded
  // machine) searched less: its energy is not comparable.
  const bool starved = (previous.time_limited || latest.time_limited) && cpu_known &&
                       *latest.cpu_s < *previous.cpu_s * (1.0 - t.time_relative);
  if (starved && *latest.energy > *previous.energy * (1.0 + t.energy_relative))
    note = "energy not compared: stopped at the time limit with less CPU (" + format("%.2f", *previous.cpu_s) +
           " s -> " + format("%.2f", *latest.cpu_s) + " s)";
  else if (*latest.energy > *previous.energy * (1.0 + t.energy_relative))
    out.push_back({"energy", *previous.energy, *latest.energy,
                   "energy " + format("%+.2f%%", 100.0 * (*latest.energy / *previous.energy - 1.0)) + " (" +
                       format("%.6f", *previous.energy) + " -> " + format("%.6f", *latest.energy) + ")" +
                       (previous.time_limited || latest.time_limited ? ", at the time limit: load-dependent" : "")});
  if (previous.node != latest.node) return out;  // another machine: times are not comparable
  const double allowed = std::max({t.time_relative, noise ? t.spread_factor * *noise : 0.0,
                                   run_sigma ? std::exp(t.spread_factor * *run_sigma) - 1.0 : 0.0});
  auto slower = [&](double before, double now) { return now > before * (1.0 + allowed) && now - before > t.time_floor_s; };
  if (previous.time_s && latest.time_s && slower(*previous.time_s, *latest.time_s) &&
      (!cpu_known || slower(*previous.cpu_s, *latest.cpu_s)))
    out.push_back({"time", *previous.time_s, *latest.time_s,
                   "time " + format("%+.0f%%", 100.0 * (*latest.time_s / *previous.time_s - 1.0)) + " (" +
                       format("%.2f", *previous.time_s) + " s -> " + format("%.2f", *latest.time_s) + " s" +
                       (cpu_known ? "; CPU " + format("%.2f", *previous.cpu_s) + " s -> " +
                                        format("%.2f", *latest.cpu_s) + " s"
                                  : "") +
                       "; allowed " + format("%.0f%%", 100.0 * allowed) + ")"});
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// (max - min) / median of `v`, when it has at least `least` values.
std::optional<double> relative_spread(const std::vector<double>& v, std::size_t least) {
  if (v.size() < least || v.size() < 2) return std::nullopt;
  const double m = median(v);
  if (!(m > 0)) return std::nullopt;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return (*hi - *lo) / m;
}

// The largest spread the task of `row` has shown: in the repeats of the last two runs,
// and across the earlier runs on the latest run's node.
std::optional<double> task_noise(const HistoryRow& row) {
  std::optional<double> noise;
  auto take = [&noise](std::optional<double> s) {
    if (s && (!noise || *s > *noise)) noise = s;
  };
  const std::size_t n = row.cells.size();
  for (std::size_t k = n >= 2 ? n - 2 : 0; k < n; ++k) take(relative_spread(row.cells[k].time_samples, 2));
  std::vector<double> earlier;
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (row.cells[k].present && row.cells[k].time_s && row.cells[k].node == row.cells.back().node)
      earlier.push_back(*row.cells[k].time_s);
  take(relative_spread(earlier, 3));
  return noise;
}

using RowMap = std::map<RowKey, HistoryRow>;

// The drift and noise of the latest run against the previous one (HistoryData::run_*).
void measure_run_noise(const RowMap& rows, const HistoryThresholds& t, HistoryData& d) {
  std::vector<double> logs, cpu_logs;
  for (const auto& [key, row] : rows) {
    (void)key;
    const HistoryCell& a = row.cells[row.cells.size() - 2];
    const HistoryCell& b = row.cells.back();
    if (!a.present || !b.present || !a.energy || !b.energy || a.time_limited || b.time_limited || a.node != b.node)
      continue;
    if (!a.time_s || !b.time_s || !(*a.time_s >= t.time_floor_s) || !(*b.time_s > 0)) continue;
    logs.push_back(std::log(*b.time_s / *a.time_s));
    if (a.cpu_s && b.cpu_s && *a.cpu_s > 0 && *b.cpu_s > 0) cpu_logs.push_back(std::log(*b.cpu_s / *a.cpu_s));
  }
  d.run_noise_tasks = static_cast<int>(logs.size());
  if (d.run_noise_tasks < kRunNoiseTasks) return;
  const double m = median(logs);
  std::vector<double> deviations;
  for (double x : logs) deviations.push_back(std::abs(x - m));
  d.run_drift = std::exp(m);
  d.run_sigma = 1.4826 * median(deviations);
  // As for one task: longer waits on a loaded machine, with the same CPU time, are not a
  // slower build.
  if (static_cast<int>(cpu_logs.size()) * 2 >= d.run_noise_tasks) d.run_cpu_drift = std::exp(median(cpu_logs));
  if (*d.run_drift > 1.0 + t.time_relative && (!d.run_cpu_drift || *d.run_cpu_drift > 1.0 + t.time_relative))
    d.run_regression = Regression{"run", 1.0, *d.run_drift,
                                  "the whole run is " + format("%.0f%%", 100.0 * (*d.run_drift - 1.0)) +
                                      " slower (median time ratio over " + std::to_string(d.run_noise_tasks) +
                                      " tasks): a slower machine, or a change that slows everything"};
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
                          int max_runs) {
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
  if (max_runs > 0 && static_cast<int>(d.runs.size()) > max_runs)
    d.runs.erase(d.runs.begin(), d.runs.end() - max_runs);

  RowMap rows;
  for (std::size_t k = 0; k < d.runs.size(); ++k)
    for (const TaskRecord& t : history.tasks(d.runs[k].id)) {
      HistoryRow& row = rows[{t.instance, t.method, t.seed}];
      if (row.cells.empty()) {
        row.instance = t.instance;
        row.method = t.method;
        row.seed = t.seed;
        row.cells.resize(d.runs.size());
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
  d.latest = d.runs.back().id;
  d.previous = d.runs.size() >= 2 ? d.runs[d.runs.size() - 2].id : 0;
  if (d.previous) measure_run_noise(rows, thresholds, d);
  for (auto& [key, row] : rows) {
    (void)key;
    row.noise = task_noise(row);
    if (d.previous) {
      const HistoryCell& previous = row.cells[row.cells.size() - 2];
      const HistoryCell& latest = row.cells.back();
      row.regressions = compare(previous, latest, row.noise, d.run_sigma, thresholds, row.note);
      if (previous.present && latest.present && previous.node != latest.node)
        row.note += (row.note.empty() ? "" : "; ") + ("time not compared: ran on " + previous.node + ", now on " +
                                                      latest.node);
    }
    d.regressions += static_cast<int>(row.regressions.size());
    d.rows.push_back(std::move(row));
  }
  if (d.run_regression) ++d.regressions;
  return d;
}

ReportSection history_section(const HistoryData& d) {
  ReportSection s;
  s.id = "history";
  s.title = "Benchmark history: suite " + d.suite;
  const HistoryThresholds& t = d.thresholds;
  const std::string rule =
      "Each cell: energy / time of one task (time: the method's wall time, else the process time; a status "
      "instead of the energy when there is no solution; \"(limit)\": the search stopped at its time limit, so the "
      "energy depends on the machine's speed and load). Flags compare the latest run with the one before it: "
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
  h << "<p class=\"small\">" << html_escape(rule) << "</p>\n<p" << (d.regressions ? " class=\"note\"" : "") << ">"
    << html_escape(verdict) << "</p>\n";
  if (!noise.empty()) h << "<p class=\"small\">" << html_escape(noise) << "</p>\n";
  m << rule << "\n\n" << (d.regressions ? "**" + verdict + "**" : verdict) << "\n\n";
  if (!noise.empty()) m << noise << "\n\n";

  // the runs
  h << "<table>\n<thead><tr><th>run</th><th>started</th><th>ended</th><th>state</th><th>commit</th><th>machine</th>"
       "<th class=\"num\">cores</th><th class=\"num\">jobs</th><th class=\"num\">tasks</th></tr></thead>\n<tbody>\n";
  m << "| run | started | ended | state | commit | machine | cores | jobs | tasks |\n|---:|---|---|---|---|---|---:|---:|---:|\n";
  for (const auto& r : d.runs) {
    const std::string tasks = std::to_string(r.tasks_recorded) + " of " + std::to_string(r.tasks_total);
    h << "<tr><td class=\"num\">" << r.id << "</td><td>" << html_escape(r.started_at) << "</td><td>"
      << html_escape(r.ended_at) << "</td><td>" << html_escape(r.state) << "</td><td class=\"order\">"
      << html_escape(r.commit) << "</td><td>" << html_escape(r.machine) << "</td><td class=\"num\">" << r.cores
      << "</td><td class=\"num\">" << r.jobs << "</td><td class=\"num\">" << tasks << "</td></tr>\n";
    m << "| " << r.id << " | " << r.started_at << " | " << r.ended_at << " | " << r.state << " | "
      << md_escape(r.commit) << " | " << md_escape(r.machine) << " | " << r.cores << " | " << r.jobs << " | " << tasks
      << " |\n";
  }
  h << "</tbody>\n</table>\n";
  m << '\n';

  // the tasks across runs
  h << "<table class=\"results\">\n<thead><tr><th>instance</th><th>method</th><th class=\"num\">seed</th>";
  m << "| instance | method | seed |";
  for (const auto& r : d.runs) {
    h << "<th class=\"num\">" << html_escape(run_heading(r)) << "</th>";
    m << ' ' << md_escape(run_heading(r)) << " |";
  }
  h << "<th>flags</th></tr></thead>\n<tbody>\n";
  m << " flags |\n|---|---|---:|";
  for (std::size_t k = 0; k < d.runs.size(); ++k) m << "---:|";
  m << "---|\n";
  for (const auto& row : d.rows) {
    std::string flags;
    for (const auto& r : row.regressions) flags += (flags.empty() ? "" : "; ") + r.text;
    const std::string note = row.note;
    h << "<tr><td>" << html_escape(row.instance) << "</td><td>" << html_escape(row.method) << "</td><td class=\"num\">"
      << seed_text(row.seed) << "</td>";
    m << "| " << md_escape(row.instance) << " | " << md_escape(row.method) << " | " << seed_text(row.seed) << " |";
    for (const auto& c : row.cells) {
      const bool bad = c.present && !c.energy;
      h << "<td class=\"num" << (bad ? " bad" : "") << "\">" << html_escape(cell_text(c)) << "</td>";
      m << ' ' << md_escape(cell_text(c)) << " |";
    }
    h << "<td" << (flags.empty() ? "" : " class=\"bad\"") << ">" << html_escape(flags)
      << (note.empty() ? "" : (flags.empty() ? "" : "; ") + html_escape(note)) << "</td></tr>\n";
    m << ' ' << md_escape(flags.empty() ? "" : "**" + flags + "**") << md_escape(note.empty() ? "" : (flags.empty() ? "" : "; ") + note)
      << " |\n";
  }
  h << "</tbody>\n</table>\n";
  s.html = h.str();
  s.markdown = m.str();
  return s;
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
