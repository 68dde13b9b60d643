#include "minlp/subset_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/infinity.hpp"

namespace multigoal {

namespace {

// Shortest path from `from` through every point of `points` to `to`, over all orders
// (at most a handful of points: choose_subset's k).
double shortest_path_through(const Vec2& from, std::vector<Vec2> points, const Vec2& to) {
  std::sort(points.begin(), points.end());
  double best = kInf;
  do {
    double length = 0.0;
    Vec2 at = from;
    for (const Vec2& p : points) length += distance(at, p), at = p;
    best = std::min(best, length + distance(at, to));
  } while (std::next_permutation(points.begin(), points.end()));
  return best;
}

}  // namespace

std::vector<int> choose_subset(const Instance& instance, const Vec2& from, const std::vector<int>& remaining, int k) {
  if (k >= static_cast<int>(remaining.size())) return remaining;
  auto point = [&](int id) { return instance.waypoints[instance.index_of(id)].p; };
  std::vector<int> chosen;
  std::vector<Vec2> points;
  while (static_cast<int>(chosen.size()) < k) {
    int best_id = -1;
    double best_length = -1.0;
    for (int id : remaining) {  // ties: the first in `remaining`
      if (std::find(chosen.begin(), chosen.end(), id) != chosen.end()) continue;
      points.push_back(point(id));
      const double length = shortest_path_through(from, points, instance.goal);
      points.pop_back();
      if (length > best_length) best_length = length, best_id = id;
    }
    chosen.push_back(best_id);
    points.push_back(point(best_id));
  }
  return chosen;
}

std::vector<int> complete_by_insertion(const Instance& instance, std::vector<int> skeleton, int fixed_visits,
                                       const std::vector<int>& missing) {
  auto point = [&](int id) { return instance.waypoints[instance.index_of(id)].p; };
  for (int id : missing) {
    const Vec2 p = point(id);
    // Inserting at position i puts p between visit i-1 (or the start) and visit i (or the goal).
    std::size_t best_at = skeleton.size();
    double best_extra = kInf;
    for (std::size_t i = static_cast<std::size_t>(fixed_visits); i <= skeleton.size(); ++i) {
      const Vec2 before = i == 0 ? instance.start : point(skeleton[i - 1]);
      const Vec2 after = i == skeleton.size() ? instance.goal : point(skeleton[i]);
      const double extra = distance(before, p) + distance(p, after) - distance(before, after);
      if (extra < best_extra) best_extra = extra, best_at = i;
    }
    skeleton.insert(skeleton.begin() + static_cast<std::ptrdiff_t>(best_at), id);
  }
  return skeleton;
}

SubsetBound subset_bound(const Instance& instance, const std::vector<int>& prefix, const std::vector<int>& subset,
                         const FixedOrderOptions& options, double deadline, double cutoff, const StopToken& stop) {
  SubsetBound bound;
  std::vector<int> ids = prefix;
  ids.insert(ids.end(), subset.begin(), subset.end());
  const Instance sub = instance_restricted_to(instance, ids);
  bound.exact = sub.waypoints.size() == instance.waypoints.size();

  FixedOrderOptions o = options;
  o.samples = 2;  // the bound needs energies; the exact case's best is sampled where it is kept
  // The listed order first (the caller's best guess), then every other.
  std::vector<std::vector<int>> perms{subset};
  std::vector<int> perm = subset;
  std::sort(perm.begin(), perm.end());
  do {
    if (perm != subset) perms.push_back(perm);
  } while (std::next_permutation(perm.begin(), perm.end()));

  double least = kInf;
  for (const std::vector<int>& perm : perms) {
    if (stop.stop_requested() || (deadline > 0 && !limit_to_deadline(o, deadline))) {
      bound.stopped = true;
      break;
    }
    std::vector<int> order = prefix;
    order.insert(order.end(), perm.begin(), perm.end());
    std::vector<double> final_x;
    Result r = solve_fixed_order(sub, order, o, nullptr, nullptr, &final_x, stop);
    ++bound.solves;
    if (r.status == Status::Interrupted || (r.status == Status::TimeLimit && deadline > 0 &&
                                            monotonic_seconds() >= deadline)) {
      bound.stopped = true;
      break;
    }
    if (r.status == Status::Infeasible) {
      // No motion within the joint limits for this order: it adds nothing to the minimum
      // (an energy of +inf), trusted as far as the NLP's word on feasibility is.
      ++bound.infeasible;
      bound.least_by_first.try_emplace(perm.front(), kInf);
      bound.energies.emplace_back(perm, kInf);
      continue;
    }
    if (!is_accurate(r.status)) {
      ++bound.failures;
      continue;
    }
    bound.energies.emplace_back(perm, r.energy);
    auto [first, inserted] = bound.least_by_first.try_emplace(perm.front(), r.energy);
    if (!inserted) first->second = std::min(first->second, r.energy);
    if (r.energy < least) {
      least = r.energy;
      bound.best_order = order;
      if (bound.exact) {
        bound.best_final_x = std::move(final_x);
        bound.best = std::move(r);
      }
    }
    if (!bound.exact && least < cutoff) {
      bound.below_cutoff = true;
      break;
    }
  }

  // Every order infeasible is a valid bound too: +inf, the node has no feasible completion.
  bound.valid = !bound.stopped && !bound.below_cutoff && bound.failures == 0 && !std::isnan(least) &&
                (std::isfinite(least) || bound.infeasible == bound.solves);
  bound.value = least;
  // Even from an incomplete enumeration the best order solved is an order of the
  // instance, good for an incumbent; only `valid` says it is the subtree's best.
  return bound;
}

}  // namespace multigoal
