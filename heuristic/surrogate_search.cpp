#include "heuristic/surrogate_search.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "base/infinity.hpp"
#include "base/run_control.hpp"
#include "heuristic/neighbours_by_length.hpp"
#include "heuristic/order_moves.hpp"
#include "heuristic/window_cache.hpp"
#include "heuristic/windowed_surrogate.hpp"
#include "solve/energy_surrogate.hpp"

namespace multigoal {

namespace {

// A neighbour whose windowed estimate is this share above the current energy or more is
// not estimated in full: where a move changes the energy little, the windowed estimate was
// within about 0.1% of the energy of the full one (tests/test_windowed_surrogate.cpp).
constexpr double kWindowScreen = 0.002;

// A neighbour scored with windows kept from an earlier base (window_cache.hpp) is scored
// again without them when that score is this share above the current energy or less: the
// ranking and the screen decide among those, and a kept window is only right to first
// order in the change of base.
constexpr double kRescoreBelow = 0.01;

}  // namespace

SurrogateSearchResult surrogate_search(const Instance& instance, const std::vector<int>& start,
                                       const LocalSearchOptions& options, int budget, std::uint64_t seed,
                                       double deadline) {
  const SurrogateOptions surrogate = options.surrogate_search_options(static_cast<int>(start.size()));
  const int pool = options.resolved_surrogate_pool(static_cast<int>(start.size()));
  const int prescreen = options.resolved_surrogate_prescreen(static_cast<int>(start.size()));
  const int restarts = options.resolved_surrogate_restarts(static_cast<int>(start.size()));
  const PathLength path_length(instance);
  // Every order estimated, with the durations its neighbours' estimates start from.
  struct Estimate {
    double energy;
    std::vector<double> durations;
  };
  std::unordered_map<std::vector<int>, Estimate, OrderHash> known;
  WindowCache windows;
  WindowCache* const cache = options.window_cache(static_cast<int>(start.size())) ? &windows : nullptr;
  SurrogateSearchResult result;
  // The estimate of `o`, started from the durations it inherits from `from` (an order
  // estimated before) or, without one, from uniform durations; nullptr once the budget or
  // the time is spent.
  auto estimate = [&](const std::vector<int>& o, const std::vector<int>* from) -> const Estimate* {
    auto it = known.find(o);
    if (it != known.end()) return &it->second;
    if (result.evaluations >= budget) return nullptr;
    if (deadline > 0 && monotonic_seconds() >= deadline) {
      result.out_of_time = true;
      return nullptr;
    }
    ++result.evaluations;
    std::vector<double> initial;
    if (from) initial = inherited_durations(instance, *from, known.at(*from).durations, o);
    SurrogateEstimate e = estimate_energy(instance, o, surrogate, initial);
    return &(known[o] = Estimate{std::isfinite(e.energy) ? e.energy : kInf, std::move(e.durations)});
  };
  // The neighbours of `o` a step estimates, in the order it tries them, each with the
  // score it is tried by: the `pool` with the shortest paths (score -inf: all tried); or,
  // with a prescreen larger than the pool, the best `pool` of the `prescreen` shortest by
  // the windowed estimate of their surrogate (windowed_surrogate.hpp: about 20x cheaper
  // than an estimate at 100 waypoints, and ranking a local optimum's neighbours as the
  // estimates do), the path length being a poor guide to the energy. Those known go by
  // their estimate.
  const std::vector<OrderMove> moves = enumerate_moves(static_cast<int>(start.size()), options.neighbourhoods);
  auto candidates = [&](const std::vector<int>& o) {
    NeighboursByLength ranked(o, moves, path_length);
    std::vector<std::pair<double, std::vector<int>>> scored;
    if (prescreen <= pool) {
      while (static_cast<int>(scored.size()) < pool) {
        std::optional<NeighboursByLength::Ranked> next = ranked.next();
        if (!next) break;
        scored.emplace_back(-kInf, std::move(next->order));
      }
      return scored;
    }
    const Estimate& here = known.at(o);
    const WindowedSurrogate windowed(instance, o, here.durations, surrogate);
    while (static_cast<int>(scored.size()) < prescreen) {
      std::optional<NeighboursByLength::Ranked> next = ranked.next();
      if (!next) break;
      double score;
      if (auto it = known.find(next->order); it != known.end()) {
        score = it->second.energy;
      } else {
        bool reused = false;
        score = here.energy + windowed.delta(next->order, cache, &reused);
        if (reused && score < here.energy * (1.0 + kRescoreBelow)) {
          score = here.energy + windowed.delta(next->order);
          ++result.rescored;
        }
        ++result.prescreened;
      }
      scored.emplace_back(std::isfinite(score) ? score : kInf, std::move(next->order));
    }
    std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    scored.resize(std::min<std::size_t>(pool, scored.size()));
    return scored;
  };
  // First improvement over each step's candidates; those whose windowed estimate is not
  // below the current energy by the screen are not estimated, so that a local optimum
  // costs windowed estimates and no full ones.
  auto descend = [&](std::vector<int> o, double e) {
    for (bool improved = true; improved;) {
      improved = false;
      for (auto& [score, next] : candidates(o)) {
        if (score >= e * (1.0 + kWindowScreen)) break;
        const Estimate* ec = estimate(next, &o);
        if (!ec) return std::make_pair(o, e);  // budget spent
        if (ec->energy < e * (1.0 - options.min_improvement)) {
          o = std::move(next);
          e = ec->energy;
          improved = true;
          break;
        }
      }
    }
    return std::make_pair(o, e);
  };
  const Estimate* e0 = estimate(start, nullptr);
  result.order = start;
  if (!e0) return result;
  std::tie(result.order, result.estimate) = descend(start, e0->energy);
  const int n = static_cast<int>(start.size());
  SplitMix64 rng(seed);
  // On few waypoints every kick soon lands on known orders: stop when kicks stop
  // costing evaluations, as they then teach nothing.
  constexpr int kStaleKicks = 20;
  int without_gain = 0;
  for (int stale = 0; n >= 3 && stale < kStaleKicks && result.evaluations < budget && without_gain < restarts;) {
    if (deadline > 0 && monotonic_seconds() >= deadline) {
      result.out_of_time = true;
      break;
    }
    const int spent = result.evaluations;
    const std::vector<int> kicked = apply_move(result.order, random_double_bridge(n, rng));
    const Estimate* ek = estimate(kicked, &result.order);
    if (!ek) break;
    const auto [local, e] = descend(kicked, ek->energy);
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
  result.windows_reused = windows.hits();
  return result;
}

}  // namespace multigoal
