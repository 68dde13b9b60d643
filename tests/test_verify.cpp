// The verifier against a motion known in closed form: smooth joint paths whose torques
// come from the inverse dynamics, so a correct replay must reproduce the paths.

#include <cmath>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "verify.hpp"

namespace multigoal {
namespace {

constexpr double kFinalTime = 4.0;

// q(t) = q0 + delta * s(u) + bulge * b(u), u = t / T, with the quintic blend s (zero
// slope and curvature at both ends) and the bump b (zero at both ends, peak 1 at u = 1/2).
// Both have zero slope at u = 0 and u = 1, so the arm starts and ends at rest.
struct ClosedFormMotion {
  RobotModel model{RobotParams{}};
  Vec2 start{1.0843, 0.459365};
  Vec2 q0 = *model.inverse_kinematics(start, Elbow::Down);
  Vec2 delta{0.8, -0.6};
  Vec2 bulge{0.3, 0.4};

  struct Point {
    Vec2 q, qd, qdd;
  };

  Point at(double t) const {
    const double u = t / kFinalTime;
    const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    const double ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
    const double dds = 60.0 * u - 180.0 * u * u + 120.0 * u * u * u;
    const double b = 16.0 * u * u * (1.0 - u) * (1.0 - u);
    const double db = 16.0 * (2.0 * u - 6.0 * u * u + 4.0 * u * u * u);
    const double ddb = 16.0 * (2.0 - 12.0 * u + 12.0 * u * u);
    Point p;
    for (int j = 0; j < 2; ++j) {
      p.q[j] = q0[j] + delta[j] * s + bulge[j] * b;
      p.qd[j] = (delta[j] * ds + bulge[j] * db) / kFinalTime;
      p.qdd[j] = (delta[j] * dds + bulge[j] * ddb) / (kFinalTime * kFinalTime);
    }
    return p;
  }

  Vec2 torque(double t) const {
    const Point p = at(t);
    return model.inverse_dynamics(p.q, p.qd, p.qdd);
  }

  Vec2 position(double t) const { return model.forward_kinematics(at(t).q); }

  // Simpson's rule on a grid far finer than the samples, so the reference energy is
  // independent of the verifier's trapezoid on the samples.
  double energy() const {
    const int intervals = 200000;  // even
    const double h = kFinalTime / intervals;
    double sum = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      const Vec2 tau = torque(i * h);
      const double weight = (i == 0 || i == intervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      sum += weight * (tau[0] * tau[0] + tau[1] * tau[1]);
    }
    return sum * h / 3.0;
  }
};

// Five waypoints visited in the order 3 1 5 2 4, at passage times off the sample grid
// except one, which sits exactly on a sample.
Result closed_form_result(int samples) {
  const ClosedFormMotion motion;
  Result result;
  result.instance.name = "closed-form";
  result.instance.start = motion.start;
  result.instance.elbow = Elbow::Down;
  result.instance.t_final = kFinalTime;
  result.instance.goal = motion.position(kFinalTime);
  result.status = Status::Optimal;
  result.order = {3, 1, 5, 2, 4};
  result.passage_times = {0.5537, 1.3171, 2.0, 2.7771, 3.4419};
  result.instance.waypoints.resize(5);
  for (std::size_t k = 0; k < result.order.size(); ++k) {
    const int id = result.order[k];
    result.instance.waypoints[id - 1] = {id, motion.position(result.passage_times[k])};
  }
  result.energy = motion.energy();

  SampledTrajectory& traj = result.trajectory;
  for (int i = 0; i < samples; ++i) {
    const double t = kFinalTime * i / (samples - 1);
    const ClosedFormMotion::Point p = motion.at(t);
    const Vec2 tau = motion.torque(t);
    traj.t.push_back(t);
    traj.q1.push_back(p.q[0]);
    traj.q2.push_back(p.q[1]);
    traj.dq1.push_back(p.qd[0]);
    traj.dq2.push_back(p.qd[1]);
    traj.tau1.push_back(tau[0]);
    traj.tau2.push_back(tau[1]);
  }
  return result;
}

bool any_failure_mentions(const VerifyReport& report, const std::string& word) {
  for (const std::string& f : report.failures)
    if (f.find(word) != std::string::npos) return true;
  return false;
}

TEST(Verify, ClosedFormMotionPasses) {
  const Result result = closed_form_result(2001);
  const VerifyReport report = verify_result(result, VerifyOptions{});
  std::cout << "2001 samples: max waypoint miss " << report.max_waypoint_miss << " m (id "
            << report.worst_waypoint_id << "), goal miss " << report.goal_miss
            << " m, final speed " << report.final_speed << " rad/s, energy relative error "
            << report.energy_relative_error << "\n";
  EXPECT_TRUE(report.passed);
  EXPECT_TRUE(report.failures.empty());
  ASSERT_EQ(report.waypoint_miss.size(), 5u);
  EXPECT_LT(report.max_waypoint_miss, 1e-4);
  EXPECT_LT(report.goal_miss, 1e-4);
  EXPECT_LT(report.final_speed, 1e-4);
  // The trapezoid on the samples errs by dt^2/12 (f'(T) - f'(0)), f = |tau|^2: 3.3e-6 here.
  EXPECT_LT(report.energy_relative_error, 1e-5);
  EXPECT_DOUBLE_EQ(report.energy_reported, result.energy);
}

TEST(Verify, ShiftedWaypointFailsAndIsNamed) {
  Result result = closed_form_result(2001);
  result.instance.waypoints[4].p[0] += 0.005;  // waypoint 5
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.worst_waypoint_id, 5);
  EXPECT_NEAR(report.max_waypoint_miss, 0.005, 1e-4);
  EXPECT_NEAR(report.waypoint_miss[2], 0.005, 1e-4);  // waypoint 5 is the third visit
  ASSERT_EQ(report.failures.size(), 1u);
  EXPECT_TRUE(any_failure_mentions(report, "Waypoint 5")) << report.failures[0];
}

TEST(Verify, WrongReportedEnergyFails) {
  Result result = closed_form_result(2001);
  result.energy *= 1.05;
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.passed);
  EXPECT_NEAR(report.energy_relative_error, 0.05 / 1.05, 1e-5);
  ASSERT_EQ(report.failures.size(), 1u);
  EXPECT_TRUE(any_failure_mentions(report, "energy")) << report.failures[0];
}

TEST(Verify, PerturbedTorquesMissWaypointsAndGoal) {
  Result result = closed_form_result(2001);
  SampledTrajectory& traj = result.trajectory;
  for (std::size_t i = 0; i < traj.size(); ++i)
    if (traj.t[i] >= 0.5 * kFinalTime) traj.tau1[i] += 0.5;
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.passed);
  EXPECT_LT(report.waypoint_miss[0], 1e-4);  // visits before the perturbation still hit
  EXPECT_LT(report.waypoint_miss[1], 1e-4);
  EXPECT_GT(report.waypoint_miss[3], 1e-2);
  EXPECT_GT(report.goal_miss, 1e-2);
  EXPECT_TRUE(any_failure_mentions(report, "goal"));
  EXPECT_TRUE(any_failure_mentions(report, "Waypoint"));
}

// The replay's error comes from interpolating the torque linearly and the energy's from
// the trapezoid, both O(dt^2): half the samples should err about four times as much.
TEST(Verify, FewerSamplesMissMore) {
  const VerifyReport fine = verify_result(closed_form_result(2001), VerifyOptions{});
  const VerifyReport coarse = verify_result(closed_form_result(1001), VerifyOptions{});
  std::cout << "1001 samples: max waypoint miss " << coarse.max_waypoint_miss << " m, goal miss "
            << coarse.goal_miss << " m\n";
  EXPECT_GT(coarse.max_waypoint_miss, 2.0 * fine.max_waypoint_miss);
  EXPECT_GT(coarse.goal_miss, 2.0 * fine.goal_miss);
  EXPECT_GT(coarse.energy_relative_error, 2.0 * fine.energy_relative_error);
}

// An arm that stays at rest: zero energy reported and recomputed, compared absolutely.
TEST(Verify, ZeroEnergyAtRestPasses) {
  Result result;
  result.status = Status::Acceptable;
  result.instance.start = {1.2, 0.3};
  result.instance.goal = result.instance.start;
  result.instance.t_final = 1.0;
  const Vec2 q0 = *RobotModel(result.instance.robot).inverse_kinematics(result.instance.start, Elbow::Down);
  result.trajectory = {{0.0, 0.5, 1.0}, {q0[0], q0[0], q0[0]}, {q0[1], q0[1], q0[1]},
                       {0, 0, 0},       {0, 0, 0},           {0, 0, 0},
                       {0, 0, 0}};
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_TRUE(report.passed);
  EXPECT_EQ(report.worst_waypoint_id, -1);
  EXPECT_EQ(report.energy_relative_error, 0.0);
  EXPECT_LT(report.goal_miss, 1e-12);
}

TEST(Verify, BadInputsThrow) {
  const Result good = closed_form_result(201);
  const VerifyOptions options;
  ASSERT_NO_THROW(verify_result(good, options));

  Result r = good;
  r.trajectory.tau2.pop_back();
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.trajectory = SampledTrajectory{};
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.passage_times.pop_back();
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.order[0] = 42;
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.order[0] = r.order[1];
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.status = Status::Infeasible;
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  std::swap(r.trajectory.t[10], r.trajectory.t[11]);
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.trajectory.t[5] = std::nan("");
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.trajectory.t.back() = 0.99 * kFinalTime;
  EXPECT_THROW(verify_result(r, options), InputError);

  r = good;
  r.passage_times[3] = kFinalTime + 1.0;
  EXPECT_THROW(verify_result(r, options), InputError);

  VerifyOptions no_steps;
  no_steps.substeps = 0;
  EXPECT_THROW(verify_result(good, no_steps), InputError);
}

TEST(Verify, ErrorMessageSaysWhatIsWrong) {
  Result r = closed_form_result(201);
  r.trajectory.tau2.pop_back();
  try {
    verify_result(r, VerifyOptions{});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tau2"), std::string::npos) << e.what();
  }
}

TEST(Verify, JsonHasEveryFieldAndTheTolerances) {
  VerifyOptions options;
  options.waypoint_tolerance = 2e-3;
  Result result = closed_form_result(2001);
  result.energy *= 1.05;
  const nlohmann::json j = verify_report_to_json(verify_result(result, options));
  for (const char* key : {"passed", "failures", "max_waypoint_miss", "worst_waypoint_id",
                          "waypoint_miss", "goal_miss", "final_speed", "energy_reported",
                          "energy_recomputed", "energy_relative_error", "tolerances"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.at("passed").get<bool>());
  EXPECT_EQ(j.at("failures").size(), 1u);
  EXPECT_EQ(j.at("waypoint_miss").size(), 5u);
  EXPECT_DOUBLE_EQ(j.at("tolerances").at("waypoint_tolerance").get<double>(), 2e-3);
  EXPECT_EQ(j.at("tolerances").at("substeps").get<int>(), 4);
  EXPECT_TRUE(j.at("tolerances").contains("goal_tolerance"));
  EXPECT_TRUE(j.at("tolerances").contains("final_speed_tolerance"));
  EXPECT_TRUE(j.at("tolerances").contains("energy_relative_tolerance"));
}

}  // namespace
}  // namespace multigoal
