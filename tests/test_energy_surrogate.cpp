// The energy surrogate (heuristic/energy_surrogate.hpp). Independent references:
// closed forms for pure rotations of joint 1 (the minimum-effort cubic and its
// integrals), a fine Simpson quadrature of ClampedCubicSpline through RobotModel's
// inverse dynamics, central finite differences for the gradient, feasible
// perturbations for the optimality of the durations, the fixed-order NLP (which
// optimises over a larger family of motions, so it may not end higher), and textbook
// values of rank correlations. The `surrogate` command is run on a small instance.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "collocation/clamped_spline.hpp"
#include "model/instance.hpp"
#include "model/robot_model.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

namespace fs = std::filesystem;
using test_support::make_instance;
using test_support::random_instance;

// M(q2) entries from docs/formulation.md, section 1, written out here rather than taken from
// RobotModel.
struct Inertia {
  double m11, m12, b;
};
Inertia inertia(const RobotParams& p, double q2) {
  const double a = p.I1 + p.I2 + p.m1 * p.r1 * p.r1 + p.m2 * (p.l1 * p.l1 + p.r2 * p.r2);
  const double b = p.m2 * p.l1 * p.r2, d = p.I2 + p.m2 * p.r2 * p.r2;
  return {a + 2.0 * b * std::cos(q2), d + b * std::cos(q2), b};
}

// The point at angle phi on the circle of radius r about the base.
Vec2 on_circle(double r, double phi) { return {r * std::cos(phi), r * std::sin(phi)}; }

// Fraction u of the time at which the rest-to-rest cubic 3u^2 - 2u^3 has covered s.
double cubic_time_at(double s) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (3 * mid * mid - 2 * mid * mid * mid < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Straight elbow (every point at full reach, q2 = 0): tau = M(0) qdd exactly, and the
// cheapest rest-to-rest curve of joint 1 over theta in time T is the cubic with
// integral of qdd^2 = 12 theta^2 / T^3; through one waypoint a quarter of the way, the
// optimal durations put the passage where that cubic has covered a quarter, and the
// energy is the cubic's.
TEST(EnergySurrogate, StraightElbowRotationIsTheMinimumEffortCubic) {
  const double theta = 1.2, T = 2.0, phi0 = 0.1;
  Instance in = make_instance("rotation", {on_circle(2.0, phi0 + 0.25 * theta)}, T);
  in.start = on_circle(2.0, phi0);
  in.goal = on_circle(2.0, phi0 + theta);
  const SurrogateEstimate e = estimate_energy(in, {1}, SurrogateOptions{});
  ASSERT_TRUE(has_solution(e.status)) << to_string(e.status) << " " << e.nlopt_result;
  const Inertia m = inertia(in.robot, 0.0);
  const double expected = (m.m11 * m.m11 + m.m12 * m.m12) * 12.0 * theta * theta / (T * T * T);
  EXPECT_NEAR(e.energy, expected, 1e-6 * expected);
  ASSERT_EQ(e.passage_times.size(), 1u);
  EXPECT_NEAR(e.passage_times[0], T * cubic_time_at(0.25), 1e-4);
  EXPECT_GT(e.uniform_energy, e.energy * 1.01);  // equal halves are clearly worse here
}

// Bent elbow, q2 fixed, equal halves, waypoint half way (so the spline is the single
// cubic): tau1 = m11 qdd, tau2 = m12 qdd + b sin q2 qd^2, the cross term integrates to
// [qd^3/3] = 0, and integral of qd^4 for the cubic is (72/35) theta^4 / T^3.
TEST(EnergySurrogate, BentElbowRotationMatchesClosedForm) {
  const double theta = 0.9, T = 1.5, q2 = 0.7;
  const RobotModel robot(RobotParams{});
  const std::vector<Vec2> points = {{0.3, q2}, {0.3 + 0.5 * theta, q2}, {0.3 + theta, q2}};
  const Inertia m = inertia(robot.params(), q2);
  const double s2 = std::sin(q2);
  const double expected = (m.m11 * m.m11 + m.m12 * m.m12) * 12.0 * theta * theta / std::pow(T, 3) +
                          m.b * m.b * s2 * s2 * 72.0 / 35.0 * std::pow(theta, 4) / std::pow(T, 3);
  // Five Gauss points integrate the degree-8 integrand exactly.
  EXPECT_NEAR(surrogate_curve_energy(robot, points, {T / 2, T / 2}, 5), expected, 1e-12 * expected);
}

// Reference: ClampedCubicSpline per joint, RobotModel::inverse_dynamics, composite
// Simpson with 2000 intervals per phase.
double simpson_energy(const RobotModel& robot, const std::vector<Vec2>& points, const std::vector<double>& h) {
  std::vector<double> knots = {0.0}, q1, q2;
  for (double v : h) knots.push_back(knots.back() + v);
  for (const Vec2& q : points) {
    q1.push_back(q[0]);
    q2.push_back(q[1]);
  }
  const ClampedCubicSpline s1(knots, q1), s2(knots, q2);
  double energy = 0.0;
  const int intervals = 2000;
  for (std::size_t p = 0; p < h.size(); ++p) {
    double sum = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      // Keep the sample inside phase p so the spline's second derivative is this phase's.
      const double t = knots[p] + h[p] * std::clamp(double(i) / intervals, 1e-12, 1.0 - 1e-12);
      const auto a = s1(t), b = s2(t);
      const Vec2 tau = robot.inverse_dynamics({a.value, b.value}, {a.slope, b.slope}, {a.curvature, b.curvature});
      const double f = tau[0] * tau[0] + tau[1] * tau[1];
      sum += f * (i == 0 || i == intervals ? 1.0 : i % 2 ? 4.0 : 2.0);
    }
    energy += sum * h[p] / (3.0 * intervals);
  }
  return energy;
}

// Random durations summing to T, each at least 0.1 T / phases.
std::vector<double> random_durations(int phases, double T, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<double> h;
  for (int p = 0; p < phases; ++p) h.push_back(0.1 + rng.uniform());
  const double sum = std::accumulate(h.begin(), h.end(), 0.0);
  for (double& v : h) v *= T / sum;
  return h;
}

TEST(EnergySurrogate, CurveEnergyMatchesFineQuadratureOfTheClampedSpline) {
  for (std::uint64_t seed : {3u, 11u}) {
    const Instance in = random_instance(seed, 6);
    const std::vector<int> order = {4, 2, 6, 1, 5, 3};
    const std::vector<Vec2> points = surrogate_joint_points(in, order);
    const std::vector<double> h = random_durations(7, in.t_final, seed + 100);
    const RobotModel robot(in.robot);
    const double reference = simpson_energy(robot, points, h);
    EXPECT_NEAR(surrogate_curve_energy(robot, points, h, 16), reference, 1e-9 * reference) << "seed " << seed;
    // Fewer points are close as well (the integrand is not a polynomial in t; these
    // random durations make fast, hard motions).
    EXPECT_NEAR(surrogate_curve_energy(robot, points, h, 5), reference, 1e-3 * reference) << "seed " << seed;
  }
}

TEST(EnergySurrogate, JointPointsAreInverseKinematicsOnTheInstanceBranch) {
  for (Elbow elbow : {Elbow::Down, Elbow::Up}) {
    Instance in = random_instance(5, 5);
    in.elbow = elbow;
    const std::vector<int> order = {3, 1, 5, 2, 4};
    const std::vector<Vec2> q = surrogate_joint_points(in, order);
    ASSERT_EQ(q.size(), 7u);
    const RobotModel robot(in.robot);
    std::vector<Vec2> targets = {in.start};
    for (int id : order) targets.push_back(in.waypoints[in.index_of(id)].p);
    targets.push_back(in.goal);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Vec2 p = robot.forward_kinematics(q[i]);
      EXPECT_NEAR(p[0], targets[i][0], 1e-12);
      EXPECT_NEAR(p[1], targets[i][1], 1e-12);
      EXPECT_TRUE(elbow == Elbow::Down ? q[i][1] >= 0 : q[i][1] <= 0);
      if (i > 0) {
        EXPECT_LE(std::abs(q[i][0] - q[i - 1][0]), M_PI + 1e-12);
      }
    }
  }
}

TEST(EnergySurrogate, GradientMatchesCentralFiniteDifferences) {
  const Instance in = random_instance(7, 6);
  const std::vector<Vec2> points = surrogate_joint_points(in, {6, 3, 1, 4, 2, 5});
  const RobotModel robot(in.robot);
  const std::vector<double> h = random_durations(7, in.t_final, 42);
  std::vector<double> gradient;
  const double e = surrogate_curve_energy(robot, points, h, 5, &gradient);
  EXPECT_EQ(e, surrogate_curve_energy(robot, points, h, 5));
  ASSERT_EQ(gradient.size(), h.size());
  double scale = 0.0;
  for (double g : gradient) scale = std::max(scale, std::abs(g));
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double step = 1e-6;
    std::vector<double> plus = h, minus = h;
    plus[k] += step;
    minus[k] -= step;
    const double fd = (surrogate_curve_energy(robot, points, plus, 5) - surrogate_curve_energy(robot, points, minus, 5)) /
                      (2 * step);
    EXPECT_NEAR(gradient[k], fd, 1e-6 * scale) << "phase " << k;
  }
}

TEST(EnergySurrogate, OptimisedDurationsSumToTFinalAreLocallyOptimalAndBeatUniform) {
  const Instance in = random_instance(9, 8);
  const std::vector<int> order = {2, 7, 5, 1, 8, 3, 6, 4};
  SurrogateOptions options;
  const SurrogateEstimate e = estimate_energy(in, order, options);
  ASSERT_TRUE(has_solution(e.status)) << to_string(e.status) << " " << e.nlopt_result;
  ASSERT_EQ(e.durations.size(), 9u);
  ASSERT_EQ(e.passage_times.size(), 8u);
  EXPECT_NEAR(std::accumulate(e.durations.begin(), e.durations.end(), 0.0), in.t_final, 1e-12);
  double t = 0.0;
  for (std::size_t k = 0; k < e.passage_times.size(); ++k) {
    t += e.durations[k];
    EXPECT_NEAR(e.passage_times[k], t, 1e-12);
  }
  for (double h : e.durations) EXPECT_GE(h, options.min_phase_duration - 1e-12);
  EXPECT_LT(e.energy, 0.99 * e.uniform_energy);
  const RobotModel robot(in.robot);
  const std::vector<Vec2> points = surrogate_joint_points(in, order);
  EXPECT_NEAR(surrogate_curve_energy(robot, points, e.durations, options.quadrature_points), e.energy, 1e-12 * e.energy);
  EXPECT_NEAR(surrogate_curve_energy(robot, points, std::vector<double>(9, in.t_final / 9), options.quadrature_points),
              e.uniform_energy, 1e-12 * e.uniform_energy);
  // No feasible shift of time from one phase to another lowers the energy.
  for (std::size_t i = 0; i < 9; ++i)
    for (std::size_t j = 0; j < 9; ++j) {
      if (i == j) continue;
      for (double shift : {1e-3, 1e-2}) {
        std::vector<double> h = e.durations;
        if (h[i] - shift < options.min_phase_duration) continue;
        h[i] -= shift;
        h[j] += shift;
        EXPECT_GE(surrogate_curve_energy(robot, points, h, options.quadrature_points), e.energy * (1 - 1e-9))
            << "moving " << shift << " s from phase " << i << " to " << j;
      }
    }
}

// The NLP optimises over every motion (and may change elbow branch), a superset of the
// surrogate's family: on these small instances it never ends higher.
TEST(EnergySurrogate, NeverBelowTheFixedOrderNlp) {
  const Instance in = random_instance(13, 4);
  FixedOrderOptions nlp;
  nlp.samples = 2;
  for (const std::vector<int>& order : {std::vector<int>{1, 2, 3, 4}, {4, 2, 1, 3}, {3, 1, 4, 2}}) {
    const SurrogateEstimate e = estimate_energy(in, order, SurrogateOptions{});
    const Result r = solve_fixed_order(in, order, nlp);
    ASSERT_TRUE(has_solution(e.status));
    ASSERT_TRUE(has_solution(r.status));
    EXPECT_GE(e.energy, r.energy * (1 - 1e-4));
  }
}

TEST(EnergySurrogate, BadOptionsAndOrdersAreInputErrorsNamingTheOption) {
  const Instance in = random_instance(1, 4);
  auto message = [&](SurrogateOptions o, std::vector<int> order = {1, 2, 3, 4}) -> std::string {
    try {
      estimate_energy(in, order, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  SurrogateOptions o;
  o.min_phase_duration = 0.0;
  EXPECT_NE(message(o).find("min_phase_duration"), std::string::npos);
  o.min_phase_duration = in.t_final / 5;  // 5 phases: the bound leaves no freedom
  EXPECT_NE(message(o).find("min_phase_duration"), std::string::npos);
  o = {};
  o.quadrature_points = 0;
  EXPECT_NE(message(o).find("quadrature_points"), std::string::npos);
  o = {};
  o.max_evaluations = 1;
  EXPECT_NE(message(o).find("max_evaluations"), std::string::npos);
  o = {};
  o.relative_tolerance = std::nan("");
  EXPECT_NE(message(o).find("relative_tolerance"), std::string::npos);
  o = {};
  o.time_limit_s = -1;
  EXPECT_NE(message(o).find("time_limit_s"), std::string::npos);
  EXPECT_NE(message({}, {1, 2, 3}).find("visit order"), std::string::npos);
  EXPECT_NE(message({}, {1, 2, 3, 3}).find("repeated"), std::string::npos);
  EXPECT_NO_THROW(SurrogateOptions{}.validate());
}

// A neighbour's estimate may start from the durations its parent's phases had: hops the
// two orders share keep theirs, the sum stays t_final, and the warm start lands on the
// same optimum as the cold one (the durations' problem has one here) and never above
// the curve energy at its own starting point.
TEST(EnergySurrogate, InheritedDurationsKeepSharedHopsAndStartTheSameOptimum) {
  const Instance in = random_instance(9, 8);
  const std::vector<int> parent = {2, 7, 5, 1, 8, 3, 6, 4};
  const SurrogateEstimate p = estimate_energy(in, parent, SurrogateOptions{});
  ASSERT_TRUE(has_solution(p.status));
  EXPECT_EQ(inherited_durations(in, parent, p.durations, parent), p.durations);
  // 2-opt on positions 2..5: the stops 5 1 8 3 are visited backwards. Phases 0, 1 and
  // 7, 8 are the same hops; phases 3..5 are the parent's 5..3 reversed; phases 2 and 6
  // (7-3 and 5-6) are new and share the time of the parent's lost hops 7-5 and 3-6.
  const std::vector<int> child = {2, 7, 3, 8, 1, 5, 6, 4};
  const std::vector<double> h = inherited_durations(in, parent, p.durations, child);
  ASSERT_EQ(h.size(), 9u);
  for (int k : {0, 1, 7, 8}) EXPECT_EQ(h[k], p.durations[k]) << "phase " << k;
  for (int k : {3, 4, 5}) EXPECT_EQ(h[k], p.durations[8 - k]) << "phase " << k;
  EXPECT_NEAR(h[2] + h[6], p.durations[2] + p.durations[6], 1e-12);
  EXPECT_GT(h[2], 0.0);
  EXPECT_GT(h[6], 0.0);
  EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), in.t_final, 1e-12);

  const SurrogateEstimate cold = estimate_energy(in, child, SurrogateOptions{});
  const SurrogateEstimate warm = estimate_energy(in, child, SurrogateOptions{}, h);
  ASSERT_TRUE(has_solution(cold.status));
  ASSERT_TRUE(has_solution(warm.status));
  EXPECT_NEAR(warm.energy, cold.energy, 1e-6 * cold.energy);
  const RobotModel robot(in.robot);
  EXPECT_LE(warm.energy, surrogate_curve_energy(robot, surrogate_joint_points(in, child), h, 5));
  EXPECT_NEAR(std::accumulate(warm.durations.begin(), warm.durations.end(), 0.0), in.t_final, 1e-9);
  EXPECT_EQ(warm.uniform_energy, cold.uniform_energy);
  // From its own optimum an estimate has little left to do.
  const SurrogateEstimate again = estimate_energy(in, child, SurrogateOptions{}, cold.durations);
  EXPECT_LT(again.evaluations, cold.evaluations);
  EXPECT_NEAR(again.energy, cold.energy, 1e-9 * cold.energy);

  auto message = [&](std::vector<double> start) -> std::string {
    try {
      estimate_energy(in, child, SurrogateOptions{}, start);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(std::vector<double>(8, 1.0)).find("8 initial durations for 9 phases"), std::string::npos);
  std::vector<double> bad = h;
  bad[4] = -1.0;
  EXPECT_NE(message(bad).find("positive"), std::string::npos);
  EXPECT_THROW(inherited_durations(in, parent, p.durations, {1, 2, 3}), std::invalid_argument);
}

TEST(EnergySurrogate, EvaluationLimitIsAStatusWithAUsableEnergy) {
  const Instance in = random_instance(9, 8);
  SurrogateOptions o;
  o.max_evaluations = 4;
  const SurrogateEstimate e = estimate_energy(in, {2, 7, 5, 1, 8, 3, 6, 4}, o);
  EXPECT_EQ(e.status, Status::IterationLimit) << e.nlopt_result;
  EXPECT_LE(e.evaluations, 4);
  EXPECT_TRUE(std::isfinite(e.energy));
  EXPECT_LE(e.energy, e.uniform_energy);
}

TEST(RankAgreement, TextbookValues) {
  const RankAgreement same = rank_agreement({1, 2, 3, 4}, {10, 20, 30, 40});
  EXPECT_DOUBLE_EQ(same.spearman, 1.0);
  EXPECT_DOUBLE_EQ(same.kendall_tau, 1.0);
  EXPECT_DOUBLE_EQ(same.pairs_ordered_correctly, 1.0);
  const RankAgreement reversed = rank_agreement({4, 3, 2, 1}, {10, 20, 30, 40}, {1, 4});
  EXPECT_DOUBLE_EQ(reversed.spearman, -1.0);
  EXPECT_DOUBLE_EQ(reversed.kendall_tau, -1.0);
  EXPECT_DOUBLE_EQ(reversed.pairs_ordered_correctly, 0.0);
  EXPECT_EQ(reversed.best_in_top_k, (std::vector<bool>{false, true}));
  // Two adjacent swaps of five: sum d^2 = 4, Spearman 1 - 6*4/120 = 0.8; 2 of 10 pairs
  // discordant, Kendall 0.6.
  const RankAgreement swapped = rank_agreement({2, 1, 4, 3, 5}, {1, 2, 3, 4, 5}, {1, 2});
  EXPECT_NEAR(swapped.spearman, 0.8, 1e-12);
  EXPECT_NEAR(swapped.kendall_tau, 0.6, 1e-12);
  EXPECT_NEAR(swapped.pairs_ordered_correctly, 0.8, 1e-12);
  EXPECT_EQ(swapped.best_in_top_k, (std::vector<bool>{false, true}));
  // A tie in the prediction: tau-b = (2 - 0) / sqrt((3 - 1)(3 - 0)); the tied pair counts half.
  const RankAgreement tied = rank_agreement({1, 1, 2}, {1, 2, 3}, {1});
  EXPECT_NEAR(tied.kendall_tau, 2.0 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(tied.pairs_ordered_correctly, 2.5 / 3.0, 1e-12);
  EXPECT_EQ(tied.best_in_top_k, (std::vector<bool>{true}));
  EXPECT_THROW(rank_agreement({1}, {1}), std::invalid_argument);
}

class SurrogateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("multigoal-surrogate-" + std::to_string(::getpid()));
    fs::create_directories(scratch_);
    instance_ = random_instance(21, 4);
    std::ofstream(scratch_ / "in.json") << instance_to_json(instance_).dump();
  }
  void TearDown() override { fs::remove_all(scratch_); }
  test_support::CommandRun run(const std::string& args) {
    return test_support::run_multigoal(scratch_, "surrogate " + test_support::quote((scratch_ / "in.json").string()) + " " + args);
  }
  fs::path scratch_;
  Instance instance_;
};

TEST_F(SurrogateCommand, OrderPrintsTheEstimateAndWritesIt) {
  const fs::path out = scratch_ / "estimate.json";
  const auto r = run("--order 3,1,4,2 --out " + test_support::quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("energy:"), std::string::npos);
  EXPECT_NE(r.out.find("passage times:"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(test_support::read_text(out));
  const SurrogateEstimate e = estimate_energy(instance_, {3, 1, 4, 2}, SurrogateOptions{});
  EXPECT_NEAR(j.at("energy").get<double>(), e.energy, 1e-9 * e.energy);
  EXPECT_EQ(j.at("passage_times").size(), 4u);
  EXPECT_EQ(j.at("order"), (std::vector<int>{3, 1, 4, 2}));
}

TEST_F(SurrogateCommand, StudyPairsSurrogateWithNlpEnergies) {
  const fs::path out = scratch_ / "study.json";
  const auto r = run("--study 6 --jobs 1 --seed 5 --quiet --out " + test_support::quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(test_support::read_text(out));
  ASSERT_EQ(j.at("pairs").size(), 6u);
  for (const auto& p : j["pairs"]) {
    const std::vector<int> order = p.at("order").get<std::vector<int>>();
    EXPECT_NO_THROW(check_visit_order(instance_, order));
    ASSERT_TRUE(p["nlp"]["energy"].is_number()) << p.dump();
    // Each pair's surrogate energy is the one estimate_energy gives for its order.
    EXPECT_NEAR(p["surrogate"]["energy"].get<double>(), estimate_energy(instance_, order, {}).energy, 1e-9);
  }
  const auto& all = j.at("agreement").at("all");
  EXPECT_EQ(all.at("items").get<int>(), 6);
  EXPECT_LE(std::abs(all.at("spearman").get<double>()), 1.0);
}

TEST_F(SurrogateCommand, BadArgumentsExitTwo) {
  EXPECT_EQ(run("").code, 2);                            // neither --order nor --study
  EXPECT_EQ(run("--order 1,2,3,4 --study 4").code, 2);   // both
  EXPECT_EQ(run("--order 1,2,3").code, 2);               // not a permutation
  EXPECT_EQ(run("--study 1").code, 2);
  EXPECT_EQ(run("--study 25").code, 2);                  // 4 waypoints have 24 orders
  EXPECT_EQ(run("--order 1,2,3,4 --quadrature-points 0").code, 2);
  EXPECT_EQ(run("--order 1,2,3,4 --min-phase 2").code, 2);
}

}  // namespace
}  // namespace multigoal
