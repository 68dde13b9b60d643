// Warm starts for neighbouring orders (src/collocation/warm_start.hpp): where each phase comes from;
// a copied or reversed phase of a solution satisfies its defects in the new order (the
// scheme is symmetric in time) and its mapped multipliers follow the rows exactly; the
// durations keep their bounds and sum; warm-started solves reach the cold solve's energy
// (0.01%) in fewer iterations; a solution warm-started from itself converges at once.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "collocation/transcription.hpp"
#include "collocation/warm_start.hpp"
#include "heuristic/order_moves.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using Kind = PhaseSource::Kind;
using test_support::random_instance;

FixedOrderOptions quick_options(int segments = 3) {
  FixedOrderOptions o;
  o.segments = segments;
  o.samples = 2;
  return o;
}

std::vector<int> ids_in_order(const Instance& in) {
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  return order;
}

int iterations(const Result& r) { return r.solver.iterations; }

TEST(WarmStart, PhaseSourcesOfATwoOptReversal) {
  // start 1 2 3 4 5 goal -> start 1 4 3 2 5 goal: phases s-1 copied, 1-4 fresh,
  // 4-3 and 3-2 reversed (old phases 3 and 2), 2-5 fresh, 5-g copied.
  const auto src = phase_sources({1, 2, 3, 4, 5}, {1, 4, 3, 2, 5});
  ASSERT_EQ(src.size(), 6u);
  EXPECT_EQ(src[0].kind, Kind::Copied);
  EXPECT_EQ(src[0].old_phase, 0);
  EXPECT_EQ(src[1].kind, Kind::Fresh);
  EXPECT_EQ(src[2].kind, Kind::Reversed);
  EXPECT_EQ(src[2].old_phase, 3);
  EXPECT_EQ(src[3].kind, Kind::Reversed);
  EXPECT_EQ(src[3].old_phase, 2);
  EXPECT_EQ(src[4].kind, Kind::Fresh);
  EXPECT_EQ(src[5].kind, Kind::Copied);
  EXPECT_EQ(src[5].old_phase, 5);
  EXPECT_THROW(phase_sources({1, 2, 3}, {1, 2}), std::invalid_argument);
  EXPECT_THROW(phase_sources({1, 2, 3}, {1, 2, 2}), std::invalid_argument);
  EXPECT_THROW(phase_sources({1, 2, 3}, {1, 2, 4}), std::invalid_argument);
}

// Arbitrary (not optimal, not feasible) old values: the mapping must hold row by row,
// so that a mapped multiplier multiplies the same constraint function.
TEST(WarmStart, CopiedAndReversedPhasesMapTheirDefectRows) {
  const Instance in = random_instance(3, 6);
  const std::vector<int> old_order = ids_in_order(in);
  const std::vector<int> new_order = {1, 5, 4, 3, 2, 6};  // 2-opt of positions 1..4
  for (int segments : {1, 2, 3}) {
    const FixedOrderOptions o = quick_options(segments);
    const FixedOrderTranscription before(fixed_order_setup(in, old_order, o));
    const FixedOrderTranscription after(fixed_order_setup(in, new_order, o));
    SplitMix64 rng(11);
    std::vector<double> x_old(before.num_variables());
    for (double& v : x_old) v = rng.uniform() - 0.5;
    for (int p = 0; p < before.num_phases(); ++p) x_old[before.duration_index(p)] = 0.1 + 0.2 * rng.uniform();
    const std::vector<double> x_new = warm_start_guess(before, old_order, x_old, new_order);
    std::vector<double> g_old(before.num_constraints()), g_new(after.num_constraints());
    before.constraints(x_old.data(), g_old.data());
    after.constraints(x_new.data(), g_new.data());
    const auto src = phase_sources(old_order, new_order);
    int checked = 0;
    for (int k = 0; k < after.num_phases(); ++k) {
      if (src[k].kind == Kind::Fresh) continue;
      for (int s = 0; s < segments; ++s)
        for (int d = 0; d < 2; ++d)
          for (int c = 0; c < 4; ++c) {
            const double expected = src[k].kind == Kind::Copied
                                        ? g_old[before.defect_row(src[k].old_phase, s, d, c)]
                                        : (c < 2 ? -1.0 : 1.0) *
                                              g_old[before.defect_row(src[k].old_phase, segments - 1 - s, 1 - d, c)];
            EXPECT_NEAR(g_new[after.defect_row(k, s, d, c)], expected, 1e-12)
                << "S=" << segments << " phase " << k << " segment " << s << " point " << d << " comp " << c;
            ++checked;
          }
    }
    EXPECT_EQ(checked, 5 * segments * 8);  // s-1, 5-4, 4-3, 3-2, 6-g; 1-5 and 2-6 are fresh
  }
}

TEST(WarmStart, GuessesKeepDurationBoundsAndSumAndCopiedPhasesStayFeasible) {
  const Instance in = random_instance(5, 6);
  const std::vector<int> order = ids_in_order(in);
  const FixedOrderOptions o = quick_options();
  NlpPoint solution;
  const Result base = solve_fixed_order(in, order, o, nullptr, &solution);
  ASSERT_TRUE(has_solution(base.status));
  const FixedOrderTranscription layout(fixed_order_setup(in, order, o));
  for (const OrderMove& m : enumerate_moves(6, NeighbourhoodOptions{})) {
    const std::vector<int> next = apply_move(order, m);
    const std::vector<double> x = warm_start_guess(layout, order, solution.x, next);
    const FixedOrderTranscription problem(fixed_order_setup(in, next, o));
    double sum = 0.0;
    for (int p = 0; p < problem.num_phases(); ++p) {
      EXPECT_GE(x[problem.duration_index(p)], o.min_phase_duration * (1 - 1e-6)) << m.describe();
      sum += x[problem.duration_index(p)];
    }
    EXPECT_NEAR(sum, in.t_final, 1e-6) << m.describe();
    std::vector<double> g(problem.num_constraints());
    problem.constraints(x.data(), g.data());
    const auto src = phase_sources(order, next);
    for (int k = 0; k < problem.num_phases(); ++k) {
      if (src[k].kind == Kind::Fresh) continue;
      for (int s = 0; s < o.segments; ++s)
        for (int d = 0; d < 2; ++d)
          for (int c = 0; c < 4; ++c) EXPECT_NEAR(g[problem.defect_row(k, s, d, c)], 0.0, 1e-7) << m.describe();
    }
    // Every waypoint is still where the old solution passed it.
    for (int k = 0; k < problem.num_phases(); ++k)
      for (int r = 0; r < 2; ++r) EXPECT_NEAR(g[problem.waypoint_row(k) + r], 0.0, 1e-7) << m.describe();
  }
}

TEST(WarmStart, FromItsOwnSolutionASolveConvergesAtOnce) {
  const Instance in = random_instance(9, 6);
  const std::vector<int> order = {3, 1, 4, 6, 2, 5};
  FixedOrderOptions o = quick_options();
  NlpPoint solution;
  const Result cold = solve_fixed_order(in, order, o, nullptr, &solution);
  ASSERT_TRUE(has_solution(cold.status));
  const Result primal = solve_fixed_order(in, order, o, &solution, nullptr);
  o.nlp.warm_start = true;
  const Result dual = solve_fixed_order(in, order, o, &solution, nullptr);
  EXPECT_NEAR(primal.energy, cold.energy, 1e-7 * cold.energy);
  EXPECT_NEAR(dual.energy, cold.energy, 1e-7 * cold.energy);
  EXPECT_LE(iterations(primal), 8) << "cold took " << iterations(cold);
  EXPECT_LE(iterations(dual), 2) << "cold took " << iterations(cold);
}

// Every 2-opt and single-waypoint move of a 6-waypoint order, solved cold and from the
// warm start of the current solution, primal only and with duals. The problem is not
// convex: a cold solve may end in another local optimum than a warm one (on this
// instance one neighbour's cold solve ends 59% above both warm ones), so agreement is
// required where the warm solves agree with each other and are not lower, and of most
// neighbours; iterations are compared where all three agree.
TEST(WarmStart, NeighboursReachTheColdEnergyInFewerIterations) {
  const Instance in = random_instance(21, 6);
  const std::vector<int> order = ids_in_order(in);
  const FixedOrderOptions o = quick_options();
  // Cold means from the minimum-jerk guess. The default cold start, the surrogate's
  // durations, is printed beside them (not asserted): it is what the local search starts
  // its solves from by default.
  FixedOrderOptions spline_guess = o;
  spline_guess.guess = DurationGuess::Spline;
  NlpPoint solution;
  ASSERT_TRUE(has_solution(solve_fixed_order(in, order, o, nullptr, &solution).status));
  const FixedOrderTranscription layout(fixed_order_setup(in, order, o));
  NeighbourhoodOptions hood;
  hood.max_run = 1;
  hood.swaps = false;
  int cold_iterations = 0, primal_iterations = 0, dual_iterations = 0, compared = 0, neighbours = 0;
  int surrogate_iterations = 0;  // where the surrogate start reaches the cold energy too
  std::vector<std::vector<int>> seen;
  for (const OrderMove& m : enumerate_moves(6, hood)) {
    const std::vector<int> next = apply_move(order, m);
    if (std::find(seen.begin(), seen.end(), next) != seen.end()) continue;
    seen.push_back(next);
    const Result cold = solve_fixed_order(in, next, spline_guess);
    const Result surrogate = solve_fixed_order(in, next, o);
    NlpPoint primal_start;
    primal_start.x = warm_start_guess(layout, order, solution.x, next);
    const Result primal = solve_fixed_order(in, next, o, &primal_start, nullptr);
    const NlpPoint dual_start = warm_start_point(layout, order, solution, next);
    FixedOrderOptions w = o;
    w.nlp.warm_start = true;
    const Result dual = solve_fixed_order(in, next, w, &dual_start, nullptr);
    ASSERT_TRUE(has_solution(cold.status) && has_solution(primal.status) && has_solution(dual.status)) << m.describe();
    ++neighbours;
    auto same = [](double a, double b) { return std::abs(a - b) <= 1e-4 * b; };
    EXPECT_TRUE(same(primal.energy, dual.energy)) << m.describe() << ": " << primal.energy << " " << dual.energy;
    if (!same(primal.energy, cold.energy) || !same(dual.energy, cold.energy)) {
      // Only a lower warm optimum is an acceptable disagreement.
      EXPECT_LT(primal.energy, cold.energy) << m.describe();
      EXPECT_LT(dual.energy, cold.energy) << m.describe();
      continue;
    }
    cold_iterations += iterations(cold);
    if (has_solution(surrogate.status) && same(surrogate.energy, cold.energy)) surrogate_iterations += iterations(surrogate);
    primal_iterations += iterations(primal);
    dual_iterations += iterations(dual);
    ++compared;
  }
  EXPECT_GT(neighbours, 25);
  EXPECT_GE(compared, neighbours * 9 / 10) << "the warm solves disagree with the cold ones too often";
  EXPECT_LT(primal_iterations, cold_iterations);
  EXPECT_LT(dual_iterations, cold_iterations);
  std::printf("[ measured ] %d neighbours, %d with the cold energy: Ipopt iterations cold %d, warm primal %d, "
              "warm primal-dual %d; the surrogate start %d\n", neighbours, compared, cold_iterations, primal_iterations,
              dual_iterations, surrogate_iterations);
}

}  // namespace
}  // namespace multigoal
