#pragma once
// The local search on the energy surrogate alone (energy_surrogate.hpp), which the order
// improvement runs in its workers to find starts far from its current best.

#include <cstdint>
#include <limits>
#include <vector>

#include "heuristic/local_search_options.hpp"
#include "model/instance.hpp"

namespace multigoal {

struct SurrogateSearchResult {
  std::vector<int> order;
  double estimate = std::numeric_limits<double>::infinity();
  int evaluations = 0;  // orders estimated (what the budget counts)
  int prescreened = 0;  // neighbours scored by the windowed estimate
  long long windows_reused = 0;  // windows of those scores taken from the window cache
  int rescored = 0;     // of those scores, made again without the cache (near the current energy)
  bool out_of_time = false;  // the deadline ended it, not its own rule or the budget
};

// An iterated local search on the surrogate alone, milliseconds per order instead of
// a fraction of a second: first-improvement descents over `surrogate_pool` neighbours a
// step (the shortest paths, or the best of `surrogate_prescreen` by their windowed
// estimate, those not screened out: surrogate_search.cpp), each estimate started from the
// durations it inherits from the order it neighbours; then random double bridges of the
// best (from `seed`), until surrogate_restarts kicks in a row gain nothing, `budget` orders
// are estimated or the deadline (monotonic_seconds, 0 = none) has passed. Where
// window_cache(N) holds, the windowed estimates reuse windows optimised under earlier bases
// (window_cache.hpp), except near the current energy. Short of the deadline it depends
// only on its arguments.
SurrogateSearchResult surrogate_search(const Instance& instance, const std::vector<int>& start,
                                       const LocalSearchOptions& options, int budget, std::uint64_t seed,
                                       double deadline);

}  // namespace multigoal
