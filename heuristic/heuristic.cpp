#include "heuristic.hpp"

#include "fixed_order_solver.hpp"  // monotonic_seconds
#include "worker_pool.hpp"         // resolve_jobs

namespace multigoal {

namespace {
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

Result run_heuristic(const Instance& instance, const HeuristicOptions& options, const HeuristicProgress& progress,
                     const StopToken& stop) {
  options.validate(instance);
  const double began = monotonic_seconds();
  MultistartOptions multistart = options.multistart;
  const double whole_limit = multistart.time_limit_s;
  if (options.improve && whole_limit > 0) multistart.time_limit_s = whole_limit * (1.0 - options.improve_share);
  Result r = run_multistart(instance, multistart, progress.multistart, stop);
  if (!options.improve) return r;
  return improve_multistart(instance, r, composed_local_search(options), progress.improve,
                            whole_limit > 0 ? began + whole_limit : 0.0, stop);
}

}  // namespace multigoal
