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
  int prescreened = 0;  // neighbours scored by one curve evaluation at inherited durations
};

// An iterated local search on the surrogate alone, milliseconds per order instead of
// a fraction of a second: first-improvement descents over `surrogate_pool` neighbours a
// step (the shortest paths, or the best of `surrogate_prescreen` by a one-evaluation
// score: surrogate_search.cpp), each estimate started from the durations it inherits
// from the order it neighbours; then random double bridges of the best (from `seed`),
// until `budget` orders are estimated or the deadline (monotonic_seconds, 0 = none) has
// passed. Short of the deadline it depends only on its arguments.
SurrogateSearchResult surrogate_search(const Instance& instance, const std::vector<int>& start,
                                       const LocalSearchOptions& options, int budget, std::uint64_t seed,
                                       double deadline);

}  // namespace multigoal
