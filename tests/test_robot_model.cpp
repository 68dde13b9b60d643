#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "model/robot_model.hpp"

namespace multigoal {
namespace {

// The default arm and an asymmetric one, whose inner workspace radius is not zero.
std::vector<RobotParams> test_robots() {
  RobotParams asymmetric;
  asymmetric.l1 = 1.3;
  asymmetric.l2 = 0.7;
  asymmetric.m1 = 2.0;
  asymmetric.m2 = 0.6;
  asymmetric.r1 = 0.4;
  asymmetric.r2 = 0.5;
  asymmetric.I1 = 0.2;
  asymmetric.I2 = 0.03;
  return {RobotParams{}, asymmetric};
}

Vec2 add(const Vec2& a, const Vec2& b, double scale = 1.0) {
  return {a[0] + scale * b[0], a[1] + scale * b[1]};
}

TEST(RobotModel, InverseKinematicsInvertsForwardKinematicsOnBothBranches) {
  std::mt19937 rng(12345);
  for (const RobotParams& params : test_robots()) {
    const RobotModel model(params);
    std::uniform_real_distribution<double> radius(model.min_reach() + 1e-6,
                                                  model.max_reach() - 1e-6);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    for (int trial = 0; trial < 500; ++trial) {
      const double r = radius(rng), phi = angle(rng);
      const Vec2 p{r * std::cos(phi), r * std::sin(phi)};
      ASSERT_TRUE(model.reachable(p));
      for (Elbow elbow : {Elbow::Down, Elbow::Up}) {
        const auto q = model.inverse_kinematics(p, elbow);
        ASSERT_TRUE(q.has_value());
        const Vec2 back = model.forward_kinematics(*q);
        EXPECT_NEAR(back[0], p[0], 1e-12);
        EXPECT_NEAR(back[1], p[1], 1e-12);
        if (elbow == Elbow::Down)
          EXPECT_GE((*q)[1], 0.0);
        else
          EXPECT_LE((*q)[1], 0.0);
        EXPECT_GT((*q)[0], -M_PI - 1e-15);
        EXPECT_LE((*q)[0], M_PI + 1e-15);
      }
    }
  }
}

TEST(RobotModel, ReachabilityMatchesTheAnnulus) {
  RobotParams params;
  params.l1 = 1.3;
  params.l2 = 0.7;
  const RobotModel model(params);
  EXPECT_DOUBLE_EQ(model.min_reach(), 0.6);
  EXPECT_DOUBLE_EQ(model.max_reach(), 2.0);
  EXPECT_TRUE(model.reachable({2.0, 0.0}));   // fully stretched
  EXPECT_TRUE(model.reachable({0.0, -0.6}));  // fully folded
  EXPECT_FALSE(model.reachable({2.001, 0.0}));
  EXPECT_FALSE(model.reachable({0.3, 0.3}));
  EXPECT_FALSE(model.inverse_kinematics({0.0, 2.5}, Elbow::Down).has_value());
  EXPECT_FALSE(model.reachable({NAN, 0.0}));
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
  const RobotModel model(test_robots()[1]);
  const Vec2 q{0.7, -1.1};
  const auto jac = model.jacobian(q);
  const double h = 1e-6;
  for (int j = 0; j < 2; ++j) {
    Vec2 dq{0.0, 0.0};
    dq[j] = h;
    const Vec2 plus = model.forward_kinematics(add(q, dq)),
               minus = model.forward_kinematics(add(q, dq, -1.0));
    EXPECT_NEAR(jac[0 * 2 + j], (plus[0] - minus[0]) / (2 * h), 1e-8);
    EXPECT_NEAR(jac[1 * 2 + j], (plus[1] - minus[1]) / (2 * h), 1e-8);
  }
}

TEST(RobotModel, InverseDynamicsUndoesForwardDynamics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  for (const RobotParams& params : test_robots()) {
    const RobotModel model(params);
    for (int trial = 0; trial < 200; ++trial) {
      const Vec2 q{value(rng), value(rng)}, qd{value(rng), value(rng)}, tau{value(rng), value(rng)};
      const Vec2 back = model.inverse_dynamics(q, qd, model.forward_dynamics(q, qd, tau));
      EXPECT_NEAR(back[0], tau[0], 1e-12);
      EXPECT_NEAR(back[1], tau[1], 1e-12);
    }
  }
}

// Kinetic energy from the links themselves: each link's centre-of-mass speed and angular
// rate, without M(q). Checks a, b, d and kinetic_energy independently.
double kinetic_energy_from_links(const RobotParams& p, const Vec2& q, const Vec2& qd) {
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s12 = std::sin(q[0] + q[1]), c12 = std::cos(q[0] + q[1]);
  const double w1 = qd[0], w2 = qd[0] + qd[1];
  const double v1x = -p.r1 * s1 * w1, v1y = p.r1 * c1 * w1;
  const double v2x = -p.l1 * s1 * w1 - p.r2 * s12 * w2, v2y = p.l1 * c1 * w1 + p.r2 * c12 * w2;
  return 0.5 * p.m1 * (v1x * v1x + v1y * v1y) + 0.5 * p.I1 * w1 * w1 +
         0.5 * p.m2 * (v2x * v2x + v2y * v2y) + 0.5 * p.I2 * w2 * w2;
}

TEST(RobotModel, KineticEnergyMatchesLinkLevelFormula) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  for (const RobotParams& params : test_robots()) {
    const RobotModel model(params);
    for (int trial = 0; trial < 100; ++trial) {
      const Vec2 q{value(rng), value(rng)}, qd{value(rng), value(rng)};
      EXPECT_NEAR(model.kinetic_energy(q, qd), kinetic_energy_from_links(params, q, qd), 1e-12);
    }
  }
}

// Work-energy theorem: with no gravity, the change of kinetic energy along a motion equals
// the work of the joint torques, integral of tau . qd dt. This holds only if the Coriolis
// terms c(q, qd) are consistent with M(q), so it checks forward_dynamics as a whole.
TEST(RobotModel, ForwardDynamicsObeysTheWorkEnergyTheorem) {
  for (const RobotParams& params : test_robots()) {
    const RobotModel model(params);
    auto torque = [](double t) {
      return Vec2{0.8 * std::sin(2.0 * t) + 0.3, -0.5 * std::cos(3.0 * t)};
    };

    // State: q1, q2, qd1, qd2 and the accumulated work W, integrated together by RK4.
    using State = std::array<double, 5>;
    auto rate = [&](double t, const State& s) {
      const Vec2 q{s[0], s[1]}, qd{s[2], s[3]}, tau = torque(t);
      const Vec2 qdd = model.forward_dynamics(q, qd, tau);
      return State{qd[0], qd[1], qdd[0], qdd[1], tau[0] * qd[0] + tau[1] * qd[1]};
    };
    auto step = [](const State& s, const State& k, double h) {
      State r;
      for (int i = 0; i < 5; ++i) r[i] = s[i] + h * k[i];
      return r;
    };

    State s{0.4, 1.2, 0.5, -0.7, 0.0};
    const double energy_before = model.kinetic_energy({s[0], s[1]}, {s[2], s[3]});
    const double h = 1e-3;
    const int steps = 3000;
    for (int n = 0; n < steps; ++n) {
      const double t = n * h;
      const State k1 = rate(t, s);
      const State k2 = rate(t + h / 2, step(s, k1, h / 2));
      const State k3 = rate(t + h / 2, step(s, k2, h / 2));
      const State k4 = rate(t + h, step(s, k3, h));
      for (int i = 0; i < 5; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    const double energy_after = model.kinetic_energy({s[0], s[1]}, {s[2], s[3]});
    const double work = s[4];
    ASSERT_GT(std::abs(work), 0.1);  // the motion is not trivial
    EXPECT_NEAR(energy_after - energy_before, work, 1e-9);
  }
}

}  // namespace
}  // namespace multigoal
