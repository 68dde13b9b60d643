#include "heuristic/heuristic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "run/worker_pool.hpp"         // resolve_jobs
#include "solve/fixed_order_solver.hpp"  // monotonic_seconds

namespace multigoal {

namespace {
// With limits and a time limit: the share of it the search without limits may use.
constexpr double kUnlimitedShare = 0.4;
// With limits: orders of the search without limits solved with them, beyond the local
// search's number of starts (some of them may have no feasible motion).
constexpr int kExtraLimitedStarts = 3;

// The local search as the run gives it: the multi-start's seed, workers and NLP options.
LocalSearchOptions composed_local_search(const HeuristicOptions& o) {
  LocalSearchOptions ls = o.local_search;
  ls.seed = o.multistart.candidates.seed;
  ls.jobs = o.multistart.jobs;
  ls.solve = o.multistart.solve;
  return ls;
}
}  // namespace

const OptionTable<HeuristicOptions>& heuristic_option_table() {
  using namespace option_range;
  using O = HeuristicOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .nested(&O::multistart, multistart_option_table(), "")
          .flag("improve", "--improve,!--paper-only", &O::improve,
                "Improve the multi-start's orders by local search (default), or stop after the paper's steps 1-6")
          .number("improve_share", "--improve-share", &O::improve_share, open(0, 1),
                  "With --time-limit: the share of it kept for the local search (the multi-start gets the rest)")
          .nested(&O::local_search, local_search_option_table(), "local_search");
  return table;
}

void HeuristicOptions::validate(const Instance& instance) const {
  heuristic_option_table().validate(*this);
  multistart.validate(instance);
  if (improve) composed_local_search(*this).validate(instance);
}

nlohmann::json HeuristicOptions::to_json() const {
  nlohmann::json j = heuristic_option_table().to_json(*this);
  j["jobs"] = resolve_jobs(multistart.jobs);
  j["local_search"] = composed_local_search(*this).to_json();
  return j;
}

namespace {

// The multi-start's report of a heuristic's result, with or without its local search.
const MultistartReport* starts_of(const Result& r) {
  if (const auto* search = report_as<LocalSearchReport>(r)) return &search->starts;
  return report_as<MultistartReport>(r);
}

// Solves each order on `instance` in this process and adds it to the multi-start result's
// candidates (rank 0: not from the paper's list), where the local search takes its starts.
// Returns the best of them that has a solution (ranks_before), trajectory included.
std::optional<Result> add_seed_candidates(const Instance& instance, const std::vector<std::vector<int>>& orders,
                         const FixedOrderOptions& solve, const char* origin, Result& multistart,
                         const ProgressSink& progress, const StopToken& stop) {
  const auto* had = report_as<MultistartReport>(multistart);
  auto report = std::make_shared<MultistartReport>(had ? *had : MultistartReport{});
  std::optional<Result> best;
  for (const auto& order : orders) {
    if (stop.stop_requested()) break;
    Result s = solve_fixed_order(instance, order, solve, stop);
    multistart.nlp_solves += s.nlp_solves;
    CandidateRecord c;
    c.origin = origin;
    c.order = order;
    c.status = s.status;
    c.energy = has_solution(s.status) ? s.energy : std::nan("");
    c.nlp_solves = s.nlp_solves;
    c.solve_time_s = s.wall_time_s;
    report->candidates.push_back(std::move(c));
    if (progress) {
      char line[160];
      std::snprintf(line, sizeof line, "%s order solved: %s %s (%.2f s)", origin, to_string(s.status),
                    has_solution(s.status) ? std::to_string(s.energy).c_str() : "", s.wall_time_s);
      progress(line);
    }
    if (has_solution(s.status) && (!best || ranks_before(s.status, s.energy, best->status, best->energy)))
      best = std::move(s);
  }
  multistart.report = std::move(report);
  return best;
}

// Distinct orders of a finished search, best first: its result's, then those its local
// search accepted on the way (latest, i.e. lowest, first), then its candidates by energy.
std::vector<std::vector<int>> orders_worth_trying(const Result& search, int count) {
  std::vector<std::vector<int>> out;
  auto add = [&](const std::vector<int>& order) {
    if (static_cast<int>(out.size()) < count && !order.empty() &&
        std::find(out.begin(), out.end(), order) == out.end())
      out.push_back(order);
  };
  if (has_solution(search.status)) add(search.order);
  if (const auto* local = report_as<LocalSearchReport>(search))
    for (auto it = local->improvements.rbegin(); it != local->improvements.rend(); ++it) add(it->order);
  std::vector<std::pair<double, std::vector<int>>> solved;
  if (const MultistartReport* starts = starts_of(search))
    for (const auto& c : starts->candidates)
      if (std::isfinite(c.energy)) solved.push_back({c.energy, c.order});
  std::stable_sort(solved.begin(), solved.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [energy, order] : solved) add(order);
  return out;
}

}  // namespace

Result run_heuristic(const Instance& instance, const HeuristicOptions& options, const HeuristicProgress& progress,
                     const StopToken& stop, const std::vector<std::vector<int>>& seed_orders) {
  options.validate(instance);
  const double began = monotonic_seconds();
  const double whole_limit = options.multistart.time_limit_s;
  if (options.improve && instance.robot.limits.any()) {
    // Limits only remove motions, so the orders that are good without them are the likely
    // good ones with them; and the NLP of an order without a feasible motion is slow to
    // say so. The search without limits finds the orders; the limited search starts from
    // them (docs/limits.md).
    Instance unlimited = instance;
    unlimited.robot.limits = JointLimits{};
    HeuristicOptions first = options;
    if (whole_limit > 0) first.multistart.time_limit_s = whole_limit * kUnlimitedShare;
    const Result free = run_heuristic(unlimited, first, progress, stop, seed_orders);
    if (progress.multistart) progress.multistart("without limits: " + std::string(to_string(free.status)) + " " +
                                                 (has_solution(free.status) ? std::to_string(free.energy) : "") +
                                                 "; solving its best orders with the limits");
    Result starts = unsolved_result(instance, free.order, Status::NotRun);
    starts.method = "multistart";
    starts.search = SearchOutcome::Complete;
    auto first_report = std::make_shared<MultistartReport>();
    if (const MultistartReport* free_starts = starts_of(free)) {
      // The orders it solves come from the search without limits, made with its options.
      first_report->params = free_starts->params;
      first_report->seed = free_starts->seed;
      first_report->summary = free_starts->summary;
    }
    starts.report = std::move(first_report);
    std::vector<std::vector<int>> tries = seed_orders;
    for (const auto& o : orders_worth_trying(free, options.local_search.starts + kExtraLimitedStarts))
      if (std::find(tries.begin(), tries.end(), o) == tries.end()) tries.push_back(o);
    const std::optional<Result> best =
        add_seed_candidates(instance, tries, options.multistart.solve, "unlimited-search", starts, progress.multistart,
                            stop);
    // Held here: `starts` is replaced below by the best order's own solve.
    const std::shared_ptr<const MethodReport> tried_report = starts.report;
    const auto& tried = dynamic_cast<const MultistartReport&>(*tried_report).candidates;
    int feasible = 0, infeasible = 0;
    for (const auto& c : tried) {
      if (has_solution(c.status)) ++feasible;
      if (c.status == Status::Infeasible) ++infeasible;
    }
    if (best) {
      // improve_multistart keeps this result when it finds nothing better: the best
      // order's own solve, trajectory included.
      const int solves = starts.nlp_solves;
      starts = *best;
      starts.method = "multistart";
      starts.search = SearchOutcome::Complete;
      starts.report = tried_report;
      starts.nlp_solves = solves;
    } else if (!tried.empty()) {
      starts.status = tried[0].status;
    }
    starts.nlp_solves += free.nlp_solves;
    starts.wall_time_s = monotonic_seconds() - began;
    Result r = improve_multistart(instance, starts, composed_local_search(options), progress.improve,
                                  whole_limit > 0 ? began + whole_limit : 0.0, stop);
    auto report = std::make_shared<LocalSearchReport>(*report_as<LocalSearchReport>(r));
    report->limits = LimitedSearchRecord{
        {free.status, has_solution(free.status) ? free.energy : std::nan(""), free.order, free.nlp_solves,
         free.wall_time_s},
        static_cast<int>(tries.size()), feasible, infeasible};
    r.report = std::move(report);
    r.wall_time_s = monotonic_seconds() - began;
    return r;
  }
  MultistartOptions multistart = options.multistart;
  if (options.improve && whole_limit > 0) multistart.time_limit_s = whole_limit * (1.0 - options.improve_share);
  Result r = run_multistart(instance, multistart, progress.multistart, stop);
  if (!seed_orders.empty()) add_seed_candidates(instance, seed_orders, options.multistart.solve, "seed", r, progress.multistart, stop);
  if (!options.improve) return r;
  return improve_multistart(instance, r, composed_local_search(options), progress.improve,
                            whole_limit > 0 ? began + whole_limit : 0.0, stop);
}

}  // namespace multigoal
