// The windowed estimate of a move's change of the energy surrogate
// (heuristic/windowed_surrogate.hpp) and the spline pieces it rests on. References: the
// spline of ClampedCubicSpline (its slopes at the knots), the uniqueness of the cubic
// spline (a piece of a spline, clamped to the whole spline's slopes at its ends, is that
// spline), and the full surrogate estimate of every neighbour (estimate_energy); a window
// kept in the window cache against the same window optimised again under the next base.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "collocation/clamped_spline.hpp"
#include "heuristic/order_moves.hpp"
#include "heuristic/window_cache.hpp"
#include "heuristic/windowed_surrogate.hpp"
#include "model/instance.hpp"
#include "model/robot_model.hpp"
#include "solve/energy_surrogate.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::random_instance;

std::vector<int> ascending(int n) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 1);
  return order;
}

// A base a search could stand on: the waypoints swept by their angle about the arm's base.
std::vector<int> swept(const Instance& in) {
  std::vector<int> order = ascending(static_cast<int>(in.waypoints.size()));
  auto angle = [&](int id) {
    const Vec2& p = in.waypoints[in.index_of(id)].p;
    return std::atan2(p[1], p[0]);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return angle(a) > angle(b); });
  return order;
}

TEST(SplinePieces, KnotVelocitiesAreTheSplineSlopes) {
  const Instance in = random_instance(3, 6);
  const std::vector<Vec2> points = surrogate_joint_points(in, ascending(6));
  const std::vector<double> h = {0.2, 0.35, 0.25, 0.3, 0.4, 0.2, 0.3};
  std::vector<Vec2> velocities;
  std::vector<double> phase_energies;
  const RobotModel robot(in.robot);
  const double energy = surrogate_curve_energy(robot, points, h, 5, nullptr, {}, &phase_energies, &velocities);
  std::vector<double> knots = {0.0}, q1, q2;
  for (double d : h) knots.push_back(knots.back() + d);
  for (const Vec2& q : points) {
    q1.push_back(q[0]);
    q2.push_back(q[1]);
  }
  const ClampedCubicSpline s1(knots, q1), s2(knots, q2);
  ASSERT_EQ(velocities.size(), points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    // Just inside the range at the ends, where the spline clamps its argument.
    const double t = std::clamp(knots[k], 1e-12, knots.back() - 1e-12);
    EXPECT_NEAR(velocities[k][0], s1(t).slope, 1e-8) << "knot " << k;
    EXPECT_NEAR(velocities[k][1], s2(t).slope, 1e-8) << "knot " << k;
  }
  EXPECT_NEAR(std::accumulate(phase_energies.begin(), phase_energies.end(), 0.0), energy, 1e-12 * energy);
}

TEST(SplinePieces, APieceClampedToTheCurvesSlopesIsThatPieceOfTheCurve) {
  const Instance in = random_instance(7, 8);
  const std::vector<Vec2> points = surrogate_joint_points(in, {3, 1, 4, 8, 5, 2, 6, 7});
  const std::vector<double> h = {0.3, 0.2, 0.25, 0.15, 0.3, 0.2, 0.25, 0.2, 0.15};
  const RobotModel robot(in.robot);
  std::vector<Vec2> velocities;
  std::vector<double> phase_energies;
  surrogate_curve_energy(robot, points, h, 5, nullptr, {}, &phase_energies, &velocities);
  const int first = 2, last = 6;  // knots of the piece
  const std::vector<Vec2> piece(points.begin() + first, points.begin() + last + 1);
  const std::vector<double> piece_h(h.begin() + first, h.begin() + last);
  std::vector<double> gradient;
  const double piece_energy =
      surrogate_curve_energy(robot, piece, piece_h, 5, &gradient, SplineEnds{velocities[first], velocities[last]});
  const double expected = std::accumulate(phase_energies.begin() + first, phase_energies.begin() + last, 0.0);
  EXPECT_NEAR(piece_energy, expected, 1e-10 * expected);
  // The gradient with clamped ends against central differences.
  for (std::size_t p = 0; p < piece_h.size(); ++p) {
    std::vector<double> up = piece_h, down = piece_h;
    const double step = 1e-6;
    up[p] += step;
    down[p] -= step;
    const SplineEnds ends{velocities[first], velocities[last]};
    const double fd = (surrogate_curve_energy(robot, piece, up, 5, nullptr, ends) -
                       surrogate_curve_energy(robot, piece, down, 5, nullptr, ends)) /
                      (2 * step);
    EXPECT_NEAR(gradient[p], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "phase " << p;
  }
}

TEST(WindowedSurrogate, TracksTheFullEstimateOfEveryNeighbour) {
  const int n = 30;
  const Instance in = random_instance(5, n, 6.0);
  SurrogateOptions options;
  const std::vector<int> base = swept(in);
  const SurrogateEstimate e0 = estimate_energy(in, base, options);
  const WindowedSurrogate windowed(in, base, e0.durations, options);
  EXPECT_NEAR(windowed.energy(), e0.energy, 1e-9 * e0.energy);
  EXPECT_EQ(windowed.delta(base), 0.0);
  std::vector<double> predicted, actual;
  double worst_near = 0.0;  // the largest error where the move changes the energy by under 5%
  int near = 0;
  for (const OrderMove& move : enumerate_moves(n, NeighbourhoodOptions{})) {
    if ((move.a * 7 + move.b * 3 + move.c) % 5 != 0) continue;  // a spread sample
    const std::vector<int> neighbour = apply_move(base, move);
    const SurrogateEstimate e =
        estimate_energy(in, neighbour, options, inherited_durations(in, base, e0.durations, neighbour));
    const double d = windowed.delta(neighbour), full = e.energy - e0.energy;
    predicted.push_back(d);
    actual.push_back(full);
    if (std::abs(full) < 0.05 * e0.energy) {
      ++near;
      worst_near = std::max(worst_near, std::abs(d - full) / e0.energy);
    }
  }
  ASSERT_GT(predicted.size(), 500u);
  ASSERT_GT(near, 50);
  const RankAgreement agreement = rank_agreement(predicted, actual);
  // Measured: rho 0.981, the worst error near the base 0.13% of its energy.
  EXPECT_GT(agreement.spearman, 0.95);
  EXPECT_LT(worst_near, 0.005);
}

// Under its own base a kept window gives what its optimisation gave, and a neighbour scored
// twice is scored the second time from the cache alone; under the next base
// (a step's accepted move) the windows away from the move are found again, and the
// estimates made of them stay within 0.2% of the energy of those the windows' own
// optimisations give, for the neighbours the screen decides on (those that change the
// energy little).
TEST(WindowCache, AKeptWindowTracksItsOwnOptimisationUnderTheNextBase) {
  const int n = 30;
  const Instance in = random_instance(5, n, 6.0);
  SurrogateOptions options;
  const std::vector<int> base = swept(in);
  const std::vector<OrderMove> moves = enumerate_moves(n, NeighbourhoodOptions{});
  auto sampled = [&](const OrderMove& move) { return (move.a * 7 + move.b * 3 + move.c) % 5 == 0; };
  WindowCache cache;
  const SurrogateEstimate e0 = estimate_energy(in, base, options);
  const WindowedSurrogate first(in, base, e0.durations, options);
  double worst_first = 0.0;
  int near_first = 0;
  for (const OrderMove& move : moves) {
    if (!sampled(move)) continue;
    const std::vector<int> neighbour = apply_move(base, move);
    // A window another neighbour opened was optimised from another start; where the
    // move changes the energy little (the screen's concern), that is the same optimum to
    // the optimiser's tolerance.
    const double fresh = first.delta(neighbour), cached = first.delta(neighbour, &cache);
    if (std::abs(fresh) <= 0.05 * e0.energy) {
      ++near_first;
      worst_first = std::max(worst_first, std::abs(cached - fresh) / e0.energy);
    }
    bool again = false;
    EXPECT_NEAR(first.delta(neighbour, &cache, &again), cached, 1e-12 * e0.energy) << move.describe();
    EXPECT_TRUE(again) << move.describe();
  }
  std::printf("[ measured ] the same base: worst of %d near moves %.2e\n", near_first, worst_first);
  ASSERT_GT(near_first, 50);
  EXPECT_LT(worst_first, 1e-6);
  ASSERT_GT(cache.misses(), 500);
  const std::vector<int> next = apply_move(base, OrderMove{MoveKind::Reversal, 12, 15, 0, false});
  const SurrogateEstimate e1 = estimate_energy(in, next, options, inherited_durations(in, base, e0.durations, next));
  const WindowedSurrogate second(in, next, e1.durations, options);
  const long long hits_before = cache.hits();
  double worst = 0.0;
  int near = 0;
  for (const OrderMove& move : moves) {
    if (!sampled(move)) continue;
    const std::vector<int> neighbour = apply_move(next, move);
    const double kept = second.delta(neighbour, &cache), own = second.delta(neighbour);
    if (std::abs(own) > 0.05 * e1.energy) continue;
    ++near;
    worst = std::max(worst, std::abs(kept - own) / e1.energy);
  }
  std::printf("[ measured ] %lld windows found again under the next base; worst of %d near moves %.2e\n",
              cache.hits() - hits_before, near, worst);
  EXPECT_GT(cache.hits() - hits_before, 300);
  ASSERT_GT(near, 50);
  EXPECT_LT(worst, 0.002);
}

}  // namespace
}  // namespace multigoal
