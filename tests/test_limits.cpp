// Joint limits, gravity and friction (docs/formulation.md, section 1b) against answers known in
// closed form: the gravity torques as the gradient of the potential energy, the shortest
// rest-to-rest time of a torque-limited joint (bang-bang), the optimal rest-to-rest
// motion of a joint with viscous friction (Pontryagin), and limited solves of a paper
// instance checked on their dense samples.

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "collocation/transcription.hpp"
#include "model/instance.hpp"
#include "model/robot_model.hpp"
#include "model/torque_effort.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {
namespace {

RobotParams vertical_arm_with_friction() {
  RobotParams p;
  p.l1 = 1.2;
  p.l2 = 0.8;
  p.m1 = 1.5;
  p.m2 = 0.7;
  p.r1 = 0.5;
  p.r2 = 0.35;
  p.I1 = 0.15;
  p.I2 = 0.05;
  p.gravity = 9.81;
  p.friction.viscous = {0.3, 0.2};
  p.friction.coulomb = {0.4, 0.25};
  p.friction.coulomb_smoothing = 0.2;
  return p;
}

TEST(JointTorques, DerivativesMatchFiniteDifferences) {
  const RobotModel model(vertical_arm_with_friction());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    JointPoint y;
    for (int i = 0; i < 6; ++i) y(i) = u(rng);
    const TorqueDerivatives t = joint_torques(model, y);
    const Vec2 tau = model.inverse_dynamics({y(0), y(1)}, {y(2), y(3)}, {y(4), y(5)});
    EXPECT_NEAR(t.tau[0], tau[0], 1e-12);
    EXPECT_NEAR(t.tau[1], tau[1], 1e-12);
    for (int i = 0; i < 6; ++i) {
      const double e = 1e-6;
      JointPoint yp = y, ym = y;
      yp(i) += e;
      ym(i) -= e;
      const TorqueDerivatives tp = joint_torques(model, yp), tm = joint_torques(model, ym);
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(t.gradient[j](i), (tp.tau[j] - tm.tau[j]) / (2 * e), 1e-6) << "joint " << j << " y" << i;
        for (int k = 0; k < 6; ++k)
          EXPECT_NEAR(t.hessian[j](k, i), (tp.gradient[j](k) - tm.gradient[j](k)) / (2 * e), 1e-6)
              << "joint " << j << " (" << k << ", " << i << ")";
      }
    }
  }
}

// V(q) = g (m1 r1 sin q1 + m2 (l1 sin q1 + r2 sin(q1 + q2))): the heights of the centres
// of mass. At rest the torques hold the arm against gravity: tau = dV/dq.
TEST(Gravity, StaticTorquesAreTheGradientOfThePotentialEnergy) {
  RobotParams p = vertical_arm_with_friction();
  const RobotModel model(p);
  auto V = [&](double q1, double q2) {
    return p.gravity * (p.m1 * p.r1 * std::sin(q1) + p.m2 * (p.l1 * std::sin(q1) + p.r2 * std::sin(q1 + q2)));
  };
  for (const Vec2 q : {Vec2{0.3, 0.7}, Vec2{-1.2, 2.5}, Vec2{M_PI / 2, 0.0}, Vec2{-M_PI / 2, 0.0}}) {
    const Vec2 tau = model.inverse_dynamics(q, {0.0, 0.0}, {0.0, 0.0});
    const double e = 1e-6;
    EXPECT_NEAR(tau[0], (V(q[0] + e, q[1]) - V(q[0] - e, q[1])) / (2 * e), 1e-7);
    EXPECT_NEAR(tau[1], (V(q[0], q[1] + e) - V(q[0], q[1] - e)) / (2 * e), 1e-7);
    // Held by exactly those torques, the arm does not accelerate.
    const Vec2 qdd = model.forward_dynamics(q, {0.0, 0.0}, tau);
    EXPECT_NEAR(qdd[0], 0.0, 1e-12);
    EXPECT_NEAR(qdd[1], 0.0, 1e-12);
  }
  // Hanging straight down (or up) the arm needs no torque at all.
  const Vec2 down = model.gravity_torque({-M_PI / 2, 0.0});
  EXPECT_NEAR(down[0], 0.0, 1e-12);
  EXPECT_NEAR(down[1], 0.0, 1e-12);
}

// The transcription's cost of holding the arm still for T: T |G(q)|^2, exactly (the
// Lobatto rule integrates a constant exactly), and its defects vanish there.
TEST(Gravity, TranscriptionChargesTheHoldingTorqueOfAnArmAtRest) {
  RobotParams p = vertical_arm_with_friction();
  const RobotModel model(p);
  const Vec2 q{0.4, 0.9};
  TranscriptionSetup s;
  s.robot = p;
  s.start_q = q;
  s.goal = model.forward_kinematics(q);
  s.t_final = 3.0;
  s.segments = 3;
  const FixedOrderTranscription tr(s);
  std::vector<double> x(tr.num_variables(), 0.0);
  x[tr.duration_index(0)] = s.t_final;
  for (int n = 0; n < tr.num_nodes(); ++n) {
    x[tr.state_index(n, 0)] = q[0];
    x[tr.state_index(n, 1)] = q[1];
  }
  const Vec2 G = model.gravity_torque(q);
  EXPECT_NEAR(tr.objective(x.data()), s.t_final * (G[0] * G[0] + G[1] * G[1]), 1e-10);
  std::vector<double> g(tr.num_constraints());
  tr.constraints(x.data(), g.data());
  for (int r = 0; r < tr.num_constraints() - 1; ++r) EXPECT_NEAR(g[r], 0.0, 1e-12) << "row " << r;
  const auto samples = tr.sample(x.data(), 11);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR(samples.tau1[i], G[0], 1e-12);
    EXPECT_NEAR(samples.tau2[i], G[1], 1e-12);
  }
}

// Joint 1 of the default arm turns by theta from rest to rest with |tau1| <= tau_max while
// joint 2 is held (a position range 1e-3 wide). With qd2 = 0 the Coriolis terms on joint 1
// vanish and tau1 = (a + 2 b cos q2) qdd1: the fastest motion is bang-bang, T* = 2
// sqrt(theta / alpha_max) with alpha_max = tau_max / (a + 2 b cos q2).
struct OneJointMove {
  double theta = 1.0, q2 = 0.5, tau_max = 1.0;
  RobotParams robot() const {
    RobotParams p;
    p.limits.torque = {tau_max, kNoLimit};
    p.limits.position_lower = {-kNoLimit, q2 - 5e-4};
    p.limits.position_upper = {kNoLimit, q2 + 5e-4};
    return p;
  }
  double shortest_time() const {
    const InertiaConstants k = RobotModel(robot()).constants();
    const double alpha = tau_max / (k.a + 2.0 * k.b * std::cos(q2));
    return 2.0 * std::sqrt(theta / alpha);
  }
  NlpSummary solve(double t_final, int segments) const {
    const RobotModel model(robot());
    TranscriptionSetup s;
    s.robot = robot();
    s.start_q = {0.0, q2};
    s.goal = model.forward_kinematics({theta, q2});
    s.t_final = t_final;
    s.segments = segments;
    FixedOrderTranscription tr(s);
    NlpOptions options;
    return solve_nlp(tr, options);
  }
};

TEST(TorqueLimit, RestToRestIsFeasibleOnePercentAboveTheBangBangTimeAndNotOneBelow) {
  const OneJointMove move;
  const double T = move.shortest_time();
  const NlpSummary above = move.solve(1.01 * T, 16);
  EXPECT_TRUE(has_solution(above.status)) << to_string(above.status) << " at 1.01 T*";
  const NlpSummary below = move.solve(0.99 * T, 16);
  EXPECT_FALSE(has_solution(below.status)) << "a motion below the bang-bang time, energy " << below.objective;
  std::cout << "T* = " << T << " s; at 1.01 T*: " << to_string(above.status) << ", at 0.99 T*: " << to_string(below.status)
            << '\n';
}

// min int tau^2 for I qdd + c qd = tau, q: 0 -> theta, at rest at both ends, in time T.
// Pontryagin: tau = alpha e^{kt} + beta (k = c / I), so qd = alpha/(2c) e^{kt} + beta/c +
// gamma e^{-kt}; three linear conditions give alpha, beta, gamma. A massless second link
// (m2 = I2 = 0) makes joint 1 a single inertia I = I1 + m1 r1^2.
TEST(Friction, ViscousRestToRestEnergyMatchesTheClosedForm) {
  RobotParams p;
  p.m2 = 0.0;
  p.I2 = 0.0;
  p.friction.viscous = {0.8, 0.0};
  const double I = p.I1 + p.m1 * p.r1 * p.r1, c = p.friction.viscous[0], k = c / I;
  const double theta = 1.0, T = 2.0, q2 = 0.5;
  Eigen::Matrix3d A;
  A << 1.0 / (2 * c), 1.0 / c, 1.0,                                                        // qd(0) = 0
      std::exp(k * T) / (2 * c), 1.0 / c, std::exp(-k * T),                                // qd(T) = 0
      (std::exp(k * T) - 1.0) / (2 * c * k), T / c, (1.0 - std::exp(-k * T)) / k;          // int qd = theta
  const Eigen::Vector3d coef = A.colPivHouseholderQr().solve(Eigen::Vector3d(0.0, 0.0, theta));
  const double alpha = coef(0), beta = coef(1);
  const double exact = alpha * alpha / (2 * k) * (std::exp(2 * k * T) - 1.0) +
                       2 * alpha * beta / k * (std::exp(k * T) - 1.0) + beta * beta * T;

  const RobotModel model(p);
  TranscriptionSetup s;
  s.robot = p;
  s.start_q = {0.0, q2};
  s.goal = model.forward_kinematics({theta, q2});
  s.t_final = T;
  s.segments = 8;
  FixedOrderTranscription tr(s);
  const NlpSummary r = solve_nlp(tr, NlpOptions{});
  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status);
  EXPECT_NEAR(r.objective, exact, 1e-7 * exact) << "closed form " << exact;
  // Without the friction the same move costs 12 I^2 theta^2 / T^3 (the cubic): friction
  // must make it dearer.
  EXPECT_GT(exact, 12.0 * I * I * theta * theta / (T * T * T));
  std::cout << "viscous rest-to-rest: NLP " << r.objective << ", closed form " << exact << '\n';
}

// ---------------------------------------------------------------------------------------
// A paper instance with limits: solve_fixed_order's motion meets them on its dense samples.

Instance lin12a() { return load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json"); }

struct Peaks {
  Vec2 torque{0.0, 0.0}, speed{0.0, 0.0};
};
Peaks peaks(const SampledTrajectory& tr) {
  Peaks p;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    p.torque = {std::max(p.torque[0], std::abs(tr.tau1[i])), std::max(p.torque[1], std::abs(tr.tau2[i]))};
    p.speed = {std::max(p.speed[0], std::abs(tr.dq1[i])), std::max(p.speed[1], std::abs(tr.dq2[i]))};
  }
  return p;
}

TEST(Limits, RefinedMotionKeepsTorqueAndSpeedLimitsOnItsDenseSamples) {
  const Instance free = lin12a();
  const std::vector<int> order = free.reference_orders.at("paper-multistart");
  const Result unlimited = solve_fixed_order(free, order, FixedOrderOptions{});
  ASSERT_TRUE(is_accurate(unlimited.status));
  const Peaks p0 = peaks(unlimited.trajectory);
  for (const char* kind : {"torque", "speed"}) {
    Instance limited = free;
    if (std::string(kind) == "torque")
      limited.robot.limits.torque = {0.7 * p0.torque[0], 0.7 * p0.torque[1]};
    else
      limited.robot.limits.speed = {0.7 * p0.speed[0], 0.7 * p0.speed[1]};
    const Result r = solve_fixed_order(limited, order, FixedOrderOptions{});
    ASSERT_TRUE(is_accurate(r.status)) << kind << ": " << to_string(r.status);
    const Peaks p = peaks(r.trajectory);
    const Vec2 limit = std::string(kind) == "torque" ? limited.robot.limits.torque : limited.robot.limits.speed;
    const Vec2 peak = std::string(kind) == "torque" ? p.torque : p.speed;
    for (int j = 0; j < 2; ++j) EXPECT_LE(peak[j], limit[j] * (1.0 + 1e-3)) << kind << " joint " << j + 1;
    // The limit binds: the motion uses it, and it costs energy.
    EXPECT_GT(std::max(peak[0] / limit[0], peak[1] / limit[1]), 0.99) << kind;
    EXPECT_GT(r.energy, unlimited.energy * (1.0 + 1e-4)) << kind;
    std::cout << kind << " limits at 70% of the unconstrained peaks: energy " << unlimited.energy << " -> "
              << r.energy << ", peak/limit " << peak[0] / limit[0] << ", " << peak[1] / limit[1] << '\n';
  }
}

TEST(Limits, AnOrderWithoutAFeasibleMotionHasNoTrajectory) {
  Instance limited = lin12a();
  limited.robot.limits.torque = {0.05, 0.05};  // far below what 4 s through 12 waypoints needs
  const Result r = solve_fixed_order(limited, limited.reference_orders.at("paper-multistart"), FixedOrderOptions{});
  EXPECT_FALSE(has_solution(r.status)) << to_string(r.status);
  EXPECT_TRUE(std::isnan(r.energy));
  EXPECT_EQ(r.trajectory.size(), 0u);
  std::cout << "torque limit 0.05 N m: " << to_string(r.status) << '\n';
}

// A joint-2 range below zero leaves only the "up" branch: the start is up, and so is every
// visit of the motion.
TEST(Limits, PositionRangeChoosesTheElbowBranchOfEveryVisit) {
  Instance limited = lin12a();
  limited.elbow = Elbow::Up;
  limited.robot.limits.position_lower = {-2.0 * M_PI, -M_PI};
  limited.robot.limits.position_upper = {2.0 * M_PI, -0.05};
  const Result r = solve_fixed_order(limited, limited.reference_orders.at("paper-multistart"), FixedOrderOptions{});
  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status);
  ASSERT_EQ(r.visit_elbows.size(), limited.waypoints.size());
  for (Elbow e : r.visit_elbows) EXPECT_EQ(e, Elbow::Up);
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) EXPECT_LE(r.trajectory.q2[i], -0.05 + 1e-3);
  const Result free = solve_fixed_order(lin12a(), lin12a().reference_orders.at("paper-multistart"), FixedOrderOptions{});
  for (Elbow e : free.visit_elbows) EXPECT_EQ(e, Elbow::Down);
}

// Joint 1 kept in [0, 3] rad (the start then fits only elbow up): which branch each visit
// takes is a choice the NLP does not change on its own. The guess on the instance's
// branch wherever it fits and the guess nearest the previous configuration end in
// different motions; the default (Best) solves both and keeps the better.
TEST(Limits, BranchChoiceUnderPositionLimitsKeepsTheBetterGuess) {
  Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LAT-12.json");
  in.elbow = Elbow::Up;
  in.robot.limits.position_lower = {0.0, -3.0};
  in.robot.limits.position_upper = {3.0, 3.0};
  const std::vector<int> order = in.reference_orders.at("paper-multistart");
  FixedOrderOptions o;
  o.branches = BranchGuess::Instance;
  const Result instance_branch = solve_fixed_order(in, order, o);
  o.branches = BranchGuess::Nearest;
  const Result nearest = solve_fixed_order(in, order, o);
  o.branches = BranchGuess::Best;
  const Result best = solve_fixed_order(in, order, o);
  ASSERT_TRUE(is_accurate(instance_branch.status) && is_accurate(nearest.status) && is_accurate(best.status));
  EXPECT_NE(instance_branch.visit_elbows, nearest.visit_elbows);
  EXPECT_NEAR(best.energy, std::min(instance_branch.energy, nearest.energy), 1e-9 * best.energy);
  EXPECT_EQ(best.nlp_solves, instance_branch.nlp_solves + nearest.nlp_solves);
  for (std::size_t i = 0; i < best.trajectory.size(); ++i) EXPECT_GE(best.trajectory.q1[i], -1e-3);
  std::cout << "branches: instance " << instance_branch.energy << ", nearest " << nearest.energy << ", kept "
            << (best.solver.branches && best.solver.branches->nearest_chosen ? "nearest" : "instance") << '\n';
}

}  // namespace
}  // namespace multigoal
