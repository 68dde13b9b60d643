// Visit orders from the geometry alone: Held-Karp (shortest path), the turning-angle
// dynamic programme, nearest neighbour, random permutations and the full enumeration.

#include "baselines/order_baselines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "heuristic/candidate_orders.hpp"

namespace multigoal {

namespace {

// Angle between (b - a) and (c - b), in [0, pi]: the same expression as the heuristic's
// total_turning_angle (heuristic/candidate_orders.cpp), so both agree to the last bit.
double turn(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double ux = b[0] - a[0], uy = b[1] - a[1];
  const double vx = c[0] - b[0], vy = c[1] - b[1];
  return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy);
}

// The waypoints sorted by id: position k holds the k-th smallest id, so "smallest
// position" is "smallest id" in the tie rules.
struct SortedPoints {
  std::vector<int> ids;
  std::vector<Vec2> p;
};

SortedPoints sorted_points(const Instance& instance) {
  std::vector<const Waypoint*> w;
  for (const auto& x : instance.waypoints) w.push_back(&x);
  std::sort(w.begin(), w.end(), [](const Waypoint* a, const Waypoint* b) { return a->id < b->id; });
  SortedPoints s;
  for (const Waypoint* x : w) {
    s.ids.push_back(x->id);
    s.p.push_back(x->p);
  }
  return s;
}

std::string format_bytes(double bytes) {
  char buf[64];
  if (bytes >= 1e15) std::snprintf(buf, sizeof buf, "%.3g bytes", bytes);
  else if (bytes >= (1 << 30)) std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / (1 << 30));
  else std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / (1 << 20));
  return buf;
}

inline int popcount(std::uint32_t x) { return __builtin_popcount(x); }
// Position of element i among the members of S (i in S).
inline int rank_in(std::uint32_t S, int i) { return popcount(S & ((std::uint32_t{1} << i) - 1)); }

}  // namespace

double path_length(const Instance& instance, const std::vector<int>& order) {
  Vec2 at = instance.start;
  double total = 0.0;
  for (int id : order) {
    const int index = instance.index_of(id);
    if (index < 0) throw InputError("path length: unknown waypoint id " + std::to_string(id));
    total += distance(at, instance.waypoints[index].p);
    at = instance.waypoints[index].p;
  }
  return total + distance(at, instance.goal);
}

// ---------------------------------------------------------------------------------------
// Held-Karp, backwards: G[S][i] is the shortest way from waypoint i, the set S (with i in
// it) visited, through every other waypoint to the goal. The order is then read forwards
// from the start, taking at each step the smallest id that keeps the optimum.

void check_shortest_path_fits(const Instance& instance) {
  const int n = static_cast<int>(instance.waypoints.size());
  if (n > kMaxHeldKarpWaypoints)
    throw InputError("shortest-path: Held-Karp is limited to " + std::to_string(kMaxHeldKarpWaypoints) +
                     " waypoints (its table doubles with each one: 168 MB at 20); instance '" + instance.name +
                     "' has " + std::to_string(n));
}

std::vector<int> shortest_path_order(const Instance& instance) {
  check_shortest_path_fits(instance);
  const int n = static_cast<int>(instance.waypoints.size());
  if (n < 1) return {};
  const SortedPoints sp = sorted_points(instance);
  std::vector<double> d(n * n), from_start(n), to_goal(n);
  for (int i = 0; i < n; ++i) {
    from_start[i] = distance(instance.start, sp.p[i]);
    to_goal[i] = distance(sp.p[i], instance.goal);
    for (int j = 0; j < n; ++j) d[i * n + j] = distance(sp.p[i], sp.p[j]);
  }
  const std::uint32_t full = (std::uint32_t{1} << n) - 1;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> G(static_cast<std::size_t>(full + 1) * n, inf);
  auto g = [&](std::uint32_t S, int i) -> double& { return G[static_cast<std::size_t>(S) * n + i]; };
  for (int i = 0; i < n; ++i) g(full, i) = to_goal[i];
  for (std::uint32_t S = full - 1; S >= 1; --S) {
    for (int i = 0; i < n; ++i) {
      if (!(S >> i & 1)) continue;
      double best = inf;
      for (int j = 0; j < n; ++j) {
        if (S >> j & 1) continue;
        best = std::min(best, d[i * n + j] + g(S | (std::uint32_t{1} << j), j));
      }
      g(S, i) = best;
    }
  }

  std::vector<int> order;
  std::uint32_t S = 0;
  int at = -1;  // the start
  double target = inf;
  for (int j = 0; j < n; ++j) target = std::min(target, from_start[j] + g(std::uint32_t{1} << j, j));
  while (S != full) {
    int chosen = -1;
    for (int j = 0; j < n && chosen < 0; ++j) {
      if (S >> j & 1) continue;
      const double step = at < 0 ? from_start[j] : d[at * n + j];
      if (step + g(S | (std::uint32_t{1} << j), j) <= target + kLengthTieTolerance_m) chosen = j;
    }
    if (chosen < 0) throw std::logic_error("shortest-path: reconstruction found no step");
    S |= std::uint32_t{1} << chosen;
    at = chosen;
    target = g(S, at);
    order.push_back(sp.ids[at]);
  }
  return order;
}

// ---------------------------------------------------------------------------------------
// Least total turning angle, backwards: F(S, i, p) is the least sum of the turns at i and
// at every later waypoint, given the set S visited (i and p in it), i the last and p the
// one before (or the start, when S = {i}), through the rest of the waypoints to the goal.
// Per set S with k members the table holds k x k entries [rank(i) * k + rank(p)], the
// diagonal rank(p) = rank(i) standing for the start (used only when k = 1).

double min_turn_memory_estimate(int n) {
  if (n < 1) return 0.0;
  const double entries = static_cast<double>(n) * (n + 1) * std::ldexp(1.0, n - 2);
  return entries * sizeof(double) + std::ldexp(1.0, n) * sizeof(std::size_t);
}

void check_min_turn_fits(const Instance& instance, std::size_t memory_limit_bytes) {
  const int n = static_cast<int>(instance.waypoints.size());
  const double estimate = min_turn_memory_estimate(n);
  if (n > kMaxMinTurnWaypoints || estimate > static_cast<double>(memory_limit_bytes))
    throw InputError("min-turn: the dynamic programme over (set, last, previous) for instance '" + instance.name +
                     "' (" + std::to_string(n) + " waypoints) needs about " + format_bytes(estimate) +
                     ", beyond the memory limit of " + format_bytes(static_cast<double>(memory_limit_bytes)) +
                     (n > kMaxMinTurnWaypoints ? " (and beyond its hard limit of " +
                                                     std::to_string(kMaxMinTurnWaypoints) + " waypoints)"
                                               : std::string(" (raise it with --memory-limit, in MiB)")));
}

std::vector<int> min_turn_order(const Instance& instance, std::size_t memory_limit_bytes) {
  check_min_turn_fits(instance, memory_limit_bytes);
  const int n = static_cast<int>(instance.waypoints.size());
  if (n < 1) return {};
  const SortedPoints sp = sorted_points(instance);
  // A[(p * n + i) * (n + 1) + j]: turn at waypoint i coming from p (n = the start) going
  // to j (n = the goal).
  const int m = n + 1;
  std::vector<double> A(static_cast<std::size_t>(m) * n * m, 0.0);
  auto point_from = [&](int p) { return p == n ? instance.start : sp.p[p]; };
  auto point_to = [&](int j) { return j == n ? instance.goal : sp.p[j]; };
  for (int p = 0; p <= n; ++p)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= n; ++j)
        if (p != i && j != i) A[(static_cast<std::size_t>(p) * n + i) * m + j] = turn(point_from(p), sp.p[i], point_to(j));
  auto angle = [&](int p, int i, int j) { return A[(static_cast<std::size_t>(p) * n + i) * m + j]; };

  const std::uint32_t full = (std::uint32_t{1} << n) - 1;
  std::vector<std::size_t> offset(static_cast<std::size_t>(full) + 2, 0);
  for (std::uint32_t S = 0; S <= full; ++S) {
    const std::size_t k = popcount(S);
    offset[S + 1] = offset[S] + k * k;
  }
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> F(offset[full + 1], inf);
  // Entry of state (S, i, p); p = -1 for the start.
  auto f = [&](std::uint32_t S, int i, int p) -> double& {
    const int k = popcount(S), ri = rank_in(S, i), rp = p < 0 ? ri : rank_in(S, p);
    return F[offset[S] + static_cast<std::size_t>(ri) * k + rp];
  };
  for (int i = 0; i < n; ++i)
    for (int p = 0; p < n; ++p)
      if (p != i || n == 1) f(full, i, p == i ? -1 : p) = angle(p == i ? n : p, i, n);

  std::vector<int> next;
  std::vector<double> next_cost;
  for (std::uint32_t S = full - 1; S >= 1; --S) {
    const int k = popcount(S);
    next.clear();
    for (int j = 0; j < n; ++j)
      if (!(S >> j & 1)) next.push_back(j);
    next_cost.resize(next.size());
    for (int i = 0; i < n; ++i) {
      if (!(S >> i & 1)) continue;
      for (std::size_t a = 0; a < next.size(); ++a) next_cost[a] = f(S | (std::uint32_t{1} << next[a]), next[a], i);
      const int ri = rank_in(S, i);
      double* row = &F[offset[S] + static_cast<std::size_t>(ri) * k];
      for (int p = 0; p < n; ++p) {
        if (!(S >> p & 1)) continue;
        if ((p == i) != (k == 1)) continue;  // the start only before the first waypoint
        const int pa = p == i ? n : p;
        const double* turns = &A[(static_cast<std::size_t>(pa) * n + i) * m];
        double best = inf;
        for (std::size_t a = 0; a < next.size(); ++a) best = std::min(best, turns[next[a]] + next_cost[a]);
        row[rank_in(S, p)] = best;
      }
    }
  }

  std::vector<int> order;
  double target = inf;
  for (int j = 0; j < n; ++j) target = std::min(target, f(std::uint32_t{1} << j, j, -1));
  std::uint32_t S = 0;
  int prev = -2, at = -1;  // -1: the start; before the first step there is no turn
  while (S != full) {
    int chosen = -1;
    for (int j = 0; j < n && chosen < 0; ++j) {
      if (S >> j & 1) continue;
      const std::uint32_t T = S | (std::uint32_t{1} << j);
      const double value = at < 0 ? f(T, j, -1) : angle(prev < 0 ? n : prev, at, j) + f(T, j, at);
      if (value <= target + kAngleTieTolerance_rad) chosen = j;
    }
    if (chosen < 0) throw std::logic_error("min-turn: reconstruction found no step");
    S |= std::uint32_t{1} << chosen;
    target = f(S, chosen, at);
    prev = at;
    at = chosen;
    order.push_back(sp.ids[at]);
  }
  return order;
}

// ---------------------------------------------------------------------------------------

std::vector<int> nearest_neighbour_order(const Instance& instance) {
  const SortedPoints sp = sorted_points(instance);
  const int n = static_cast<int>(sp.ids.size());
  std::vector<bool> used(n, false);
  std::vector<int> order;
  Vec2 at = instance.start;
  for (int step = 0; step < n; ++step) {
    int chosen = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (used[j]) continue;
      const double dj = distance(at, sp.p[j]);
      if (chosen < 0 || dj < best - kLengthTieTolerance_m) {
        chosen = j;
        best = dj;
      }
    }
    used[chosen] = true;
    at = sp.p[chosen];
    order.push_back(sp.ids[chosen]);
  }
  return order;
}

namespace {
// Uniform in [0, bound) without modulo bias: draws at or above the largest multiple of
// bound that fits in 64 bits are rejected.
std::uint64_t uniform_below(SplitMix64& rng, std::uint64_t bound) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % bound;
  while (true) {
    const std::uint64_t x = rng.next();
    if (x < limit) return x % bound;
  }
}

std::vector<int> shuffled(const std::vector<int>& ids, SplitMix64& rng) {
  std::vector<int> order = ids;
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[uniform_below(rng, i)]);
  return order;
}
}  // namespace

std::vector<int> random_order(const Instance& instance, std::uint64_t seed) {
  return random_orders(instance, seed, 1).front();
}

std::vector<std::vector<int>> random_orders(const Instance& instance, std::uint64_t seed, int count) {
  const std::vector<int> ids = sorted_points(instance).ids;
  SplitMix64 rng(seed);
  std::vector<std::vector<int>> orders;
  for (int c = 0; c < count; ++c) orders.push_back(shuffled(ids, rng));
  return orders;
}

void check_exhaustive_fits(const Instance& instance) {
  const int n = static_cast<int>(instance.waypoints.size());
  if (n > kMaxExhaustiveWaypoints) {
    double orders = 1;
    for (int k = 2; k <= n; ++k) orders *= k;
    char count[64];
    std::snprintf(count, sizeof count, "%.0f", orders);
    throw InputError("exhaustive: enumeration of every order is limited to " + std::to_string(kMaxExhaustiveWaypoints) +
                     " waypoints (8! = 40320 solves); instance '" + instance.name + "' has " + std::to_string(n) +
                     " waypoints, " + count + " orders");
  }
}

std::vector<std::vector<int>> all_orders(const Instance& instance) {
  check_exhaustive_fits(instance);
  std::vector<int> order = sorted_points(instance).ids;
  std::vector<std::vector<int>> orders;
  do orders.push_back(order);
  while (std::next_permutation(order.begin(), order.end()));
  return orders;
}

}  // namespace multigoal
