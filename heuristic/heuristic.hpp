#pragma once
// The heuristic as `multigoal heuristic` runs it: the paper's multi-start
// (multistart.hpp), then by default the order local search (local_search.hpp) from its
// result, the two stages sharing the seed, the workers, the per-NLP options and, when
// the run has a time limit, its budget.

#include "base/option_table.hpp"
#include "heuristic/local_search.hpp"
#include "heuristic/multistart.hpp"
#include "solve/result.hpp"

namespace multigoal {

struct HeuristicOptions {
  MultistartOptions multistart;      // its time_limit_s is the whole run's
  LocalSearchOptions local_search;   // its seed, jobs and solve are the multi-start's
  bool improve = true;               // false: the paper's steps 1-6 only
  // With a time limit: the share of it kept for the local search (the multi-start gets
  // the rest; the local search may use what the multi-start leaves).
  double improve_share = 0.5;

  void validate(const Instance& instance) const;  // throws InputError naming the option
  nlohmann::json to_json() const;
};
// The multi-start's options beside its own, the local search's under "local_search".
const OptionTable<HeuristicOptions>& heuristic_option_table();

// Progress lines of the two stages.
struct HeuristicProgress {
  ProgressSink multistart, improve;
};

// The multi-start's result (method "multistart") when options.improve is off, else the
// improved one (method "multistart+ls", improve_multistart). `seed_orders` (e.g. the best
// order of a neighbouring problem) are solved beside the multi-start's candidates, and
// the local search may start from them.
// With joint limits and options.improve, the order search runs first without the limits
// (docs/limits.md): its best orders, solved with the limits, start the local search on
// the limited instance.
Result run_heuristic(const Instance& instance, const HeuristicOptions& options, const HeuristicProgress& progress = {},
                     const StopToken& stop = StopToken::signals(),
                     const std::vector<std::vector<int>>& seed_orders = {});

}  // namespace multigoal
