#include "heuristic/surrogate_search.hpp"

#include <cmath>
#include <optional>
#include <unordered_map>

#include "base/run_control.hpp"
#include "heuristic/neighbours_by_length.hpp"
#include "heuristic/order_moves.hpp"
#include "solve/energy_surrogate.hpp"

namespace multigoal {

SurrogateSearchResult surrogate_search(const Instance& instance, const std::vector<int>& start,
                                       const LocalSearchOptions& options, int budget, std::uint64_t seed,
                                       double deadline) {
  const SurrogateOptions surrogate = options.surrogate_options();
  const int pool = options.resolved_surrogate_pool(static_cast<int>(start.size()));
  const PathLength path_length(instance);
  std::unordered_map<std::vector<int>, double, OrderHash> known;
  SurrogateSearchResult result;
  auto estimate = [&](const std::vector<int>& o) -> std::optional<double> {
    auto it = known.find(o);
    if (it != known.end()) return it->second;
    if (result.evaluations >= budget || (deadline > 0 && monotonic_seconds() >= deadline)) return std::nullopt;
    ++result.evaluations;
    double e = estimate_energy(instance, o, surrogate).energy;
    if (!std::isfinite(e)) e = std::numeric_limits<double>::infinity();
    return known[o] = e;
  };
  // Each step estimates the `pool` distinct neighbours with the shortest paths, first
  // improvement taken.
  const std::vector<OrderMove> moves = enumerate_moves(static_cast<int>(start.size()), options.neighbourhoods);
  auto descend = [&](std::vector<int> o, double e) {
    for (bool improved = true; improved;) {
      improved = false;
      NeighboursByLength ranked(o, moves, path_length);
      for (int taken = 0; taken < pool; ++taken) {
        std::optional<NeighboursByLength::Ranked> next = ranked.next();
        if (!next) break;
        const std::optional<double> ec = estimate(next->order);
        if (!ec) return std::make_pair(o, e);  // budget spent
        if (*ec < e * (1.0 - options.min_improvement)) {
          o = std::move(next->order);
          e = *ec;
          improved = true;
          break;
        }
      }
    }
    return std::make_pair(o, e);
  };
  const std::optional<double> e0 = estimate(start);
  result.order = start;
  if (!e0) return result;
  std::tie(result.order, result.estimate) = descend(start, *e0);
  const int n = static_cast<int>(start.size());
  SplitMix64 rng(seed);
  // On few waypoints every kick soon lands on known orders: stop when kicks stop
  // costing evaluations, as they then teach nothing.
  constexpr int kStaleKicks = 20;
  int without_gain = 0;
  for (int stale = 0; n >= 3 && stale < kStaleKicks && result.evaluations < budget && without_gain < options.restarts;) {
    if (deadline > 0 && monotonic_seconds() >= deadline) break;
    const int spent = result.evaluations;
    const std::vector<int> kicked = apply_move(result.order, random_double_bridge(n, rng));
    const std::optional<double> ek = estimate(kicked);
    if (!ek) break;
    const auto [local, e] = descend(kicked, *ek);
    if (e < result.estimate * (1.0 - options.min_improvement)) {
      result.order = local;
      result.estimate = e;
      without_gain = 0;
    } else {
      ++without_gain;
      if (e < result.estimate) {
        result.order = local;
        result.estimate = e;
      }
    }
    stale = result.evaluations == spent ? stale + 1 : 0;
  }
  return result;
}

}  // namespace multigoal
