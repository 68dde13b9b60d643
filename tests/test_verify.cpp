// The verifier against a motion known in closed form: smooth joint paths whose torques
// come from the inverse dynamics, so a correct replay must reproduce the paths. A second,
// long motion (30 phases over 30 s) separates the judged per-phase replay from the
// open-loop one, whose drift grows with the horizon.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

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

// A long motion in closed form: q_j(t) = q0_j + sum_m c_jm (1 - cos(w_m t)), with
// w_m = 2 pi n_m / T. It starts at rest at q0 and, every w_m T being a multiple of 2 pi,
// ends at rest; in between it sways back and forth through 30 phases of one second each.
constexpr double kLongTime = 30.0;
constexpr int kLongVisits = 29;

struct LongMotion {
  RobotModel model{RobotParams{}};
  Vec2 start{1.0843, 0.459365};
  Vec2 q0 = *model.inverse_kinematics(start, Elbow::Down);
  static constexpr int kHarmonics = 2;
  double cycles[kHarmonics] = {3.0, 7.0};                   // n_m, over the horizon
  double amplitude[2][kHarmonics] = {{0.4, 0.15}, {-0.3, 0.2}};  // c_jm [rad]

  ClosedFormMotion::Point at(double t) const {
    ClosedFormMotion::Point p{};
    for (int j = 0; j < 2; ++j) {
      p.q[j] = q0[j];
      for (int m = 0; m < kHarmonics; ++m) {
        const double w = 2.0 * M_PI * cycles[m] / kLongTime;
        p.q[j] += amplitude[j][m] * (1.0 - std::cos(w * t));
        p.qd[j] += amplitude[j][m] * w * std::sin(w * t);
        p.qdd[j] += amplitude[j][m] * w * w * std::cos(w * t);
      }
    }
    return p;
  }

  Vec2 torque(double t) const {
    const ClosedFormMotion::Point p = at(t);
    return model.inverse_dynamics(p.q, p.qd, p.qdd);
  }

  Vec2 position(double t) const { return model.forward_kinematics(at(t).q); }

  // Simpson's rule on a grid finer than any sampling below.
  double energy() const {
    const int intervals = 60000;  // even
    const double h = kLongTime / intervals;
    double sum = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      const Vec2 tau = torque(i * h);
      const double weight = (i == 0 || i == intervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      sum += weight * (tau[0] * tau[0] + tau[1] * tau[1]);
    }
    return sum * h / 3.0;
  }
};

// Sets the instance's waypoint visited k-th (0-based) where the motion is at its passage time.
void place_waypoint(Result& result, std::size_t k, const Vec2& p) {
  const int id = result.order[k];
  for (Waypoint& w : result.instance.waypoints)
    if (w.id == id) w.p = p;
}

// kLongVisits waypoints, passage time k seconds plus half a sample interval, so every
// phase (after the first) starts midway between two samples, where the interpolation of
// the start state errs most. Visit order: ids 1 8 15 ... (7k mod 29, a permutation).
Result long_horizon_result(int samples) {
  const LongMotion motion;
  const double dt = kLongTime / (samples - 1);
  Result result;
  result.instance.name = "long-closed-form";
  result.instance.start = motion.start;
  result.instance.elbow = Elbow::Down;
  result.instance.t_final = kLongTime;
  result.instance.goal = motion.position(kLongTime);
  result.status = Status::Optimal;
  for (int k = 0; k < kLongVisits; ++k) {
    result.order.push_back(7 * k % kLongVisits + 1);
    result.passage_times.push_back((k + 1) * kLongTime / (kLongVisits + 1) + 0.5 * dt);
  }
  for (int id = 1; id <= kLongVisits; ++id) result.instance.waypoints.push_back({id, {0.0, 0.0}});
  for (std::size_t k = 0; k < result.order.size(); ++k)
    place_waypoint(result, k, motion.position(result.passage_times[k]));
  result.energy = motion.energy();

  SampledTrajectory& traj = result.trajectory;
  for (int i = 0; i < samples; ++i) {
    const double t = (i + 1 == samples) ? kLongTime : i * dt;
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

  VerifyOptions negative_junction;
  negative_junction.junction_speed_tolerance = -1.0;
  EXPECT_THROW(verify_result(good, negative_junction), InputError);

  EXPECT_EQ(replay_mode_from_string("per-phase"), ReplayMode::PerPhase);
  EXPECT_EQ(replay_mode_from_string(to_string(ReplayMode::OpenLoop)), ReplayMode::OpenLoop);
  EXPECT_THROW(replay_mode_from_string("closed-loop"), InputError);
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
                          "energy_recomputed", "energy_relative_error", "tolerances",
                          // added with the per-phase replay
                          "replay", "worst_waypoint_visit", "worst_waypoint_time",
                          "junction_angle_defect", "junction_angle_defect_visit",
                          "junction_speed_defect", "junction_speed_defect_visit",
                          "open_loop_max_waypoint_miss", "open_loop_worst_waypoint_id",
                          "open_loop_worst_waypoint_visit", "open_loop_worst_waypoint_time",
                          "open_loop_waypoint_miss", "open_loop_goal_miss", "open_loop_final_speed"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.at("passed").get<bool>());
  EXPECT_EQ(j.at("failures").size(), 1u);
  EXPECT_EQ(j.at("replay").get<std::string>(), "per-phase");
  EXPECT_EQ(j.at("waypoint_miss").size(), 5u);
  EXPECT_EQ(j.at("open_loop_waypoint_miss").size(), 5u);
  EXPECT_TRUE(j.at("tolerances").contains("junction_angle_tolerance"));
  EXPECT_TRUE(j.at("tolerances").contains("junction_speed_tolerance"));
  EXPECT_DOUBLE_EQ(j.at("tolerances").at("waypoint_tolerance").get<double>(), 2e-3);
  EXPECT_EQ(j.at("tolerances").at("substeps").get<int>(), 4);
  EXPECT_TRUE(j.at("tolerances").contains("goal_tolerance"));
  EXPECT_TRUE(j.at("tolerances").contains("final_speed_tolerance"));
  EXPECT_TRUE(j.at("tolerances").contains("energy_relative_tolerance"));
}

// ---------------------------------------------------------------------------------------
// Long horizons: the per-phase replay (judged) against the open-loop one (reported).

TEST(Verify, LongHorizonEveryPhaseIsAccurate) {
  const Result result = long_horizon_result(6001);
  const VerifyReport report = verify_result(result, VerifyOptions{});
  std::cout << "30 s, 29 visits, 6001 samples: per-phase miss " << report.max_waypoint_miss << " m (visit "
            << report.worst_waypoint_visit << "), goal " << report.goal_miss << " m, junctions "
            << report.junction_angle_defect << " rad / " << report.junction_speed_defect
            << " rad/s; open loop miss " << report.open_loop_max_waypoint_miss << " m, goal "
            << report.open_loop_goal_miss << " m\n";
  for (const std::string& f : report.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(report.passed);
  EXPECT_EQ(report.replay, ReplayMode::PerPhase);
  ASSERT_EQ(report.waypoint_miss.size(), static_cast<std::size_t>(kLongVisits));
  for (std::size_t k = 0; k < report.waypoint_miss.size(); ++k) EXPECT_LT(report.waypoint_miss[k], 1e-5) << "visit " << k + 1;
  EXPECT_LT(report.goal_miss, 1e-5);
  EXPECT_LT(report.final_speed, 1e-4);
  EXPECT_LT(report.junction_angle_defect, 1e-5);
  EXPECT_LT(report.junction_speed_defect, 1e-4);
  EXPECT_EQ(report.open_loop_waypoint_miss.size(), report.waypoint_miss.size());
  // The worst visit is reported consistently with the per-visit figures.
  ASSERT_GE(report.worst_waypoint_visit, 1);
  const std::size_t worst = static_cast<std::size_t>(report.worst_waypoint_visit - 1);
  EXPECT_EQ(result.order[worst], report.worst_waypoint_id);
  EXPECT_DOUBLE_EQ(report.waypoint_miss[worst], report.max_waypoint_miss);
  EXPECT_DOUBLE_EQ(report.worst_waypoint_time, result.passage_times[worst]);
}

// A smooth torque bump on joint 1 inside the third phase only (zero at every sample
// outside it): the per-phase replay names that visit and no other; the open-loop replay
// carries the error into every later visit.
TEST(Verify, TorqueBumpInOnePhaseFailsThatWaypointOnly) {
  Result result = long_horizon_result(6001);
  const double from = result.passage_times[1], to = result.passage_times[2];
  SampledTrajectory& traj = result.trajectory;
  for (std::size_t i = 0; i < traj.size(); ++i)
    if (traj.t[i] > from && traj.t[i] < to) traj.tau1[i] += 0.05 * std::pow(std::sin(M_PI * (traj.t[i] - from) / (to - from)), 2);
  const VerifyReport report = verify_result(result, VerifyOptions{});
  double elsewhere = 0.0;
  for (std::size_t k = 0; k < report.waypoint_miss.size(); ++k)
    if (k != 2) elsewhere = std::max(elsewhere, report.waypoint_miss[k]);
  std::cout << "bump in phase 3: per-phase miss at visit 3 " << report.waypoint_miss[2] << " m, elsewhere at most "
            << elsewhere << " m; open loop at the last visit " << report.open_loop_waypoint_miss.back() << " m\n";
  EXPECT_FALSE(report.passed);
  EXPECT_EQ(report.worst_waypoint_visit, 3);
  EXPECT_EQ(report.worst_waypoint_id, result.order[2]);
  EXPECT_GT(report.waypoint_miss[2], 1e-2);
  for (std::size_t k = 0; k < report.waypoint_miss.size(); ++k)
    if (k != 2) {
      EXPECT_LT(report.waypoint_miss[k], 1e-5) << "visit " << k + 1;
    }
  EXPECT_LT(report.goal_miss, 1e-5);
  EXPECT_LT(report.final_speed, 1e-4);
  const std::string named = "Waypoint " + std::to_string(result.order[2]) + " (visit 3)";
  EXPECT_TRUE(any_failure_mentions(report, named)) << (report.failures.empty() ? "" : report.failures[0]);
  EXPECT_TRUE(any_failure_mentions(report, "1 of 29 visits")) << report.failures[0];
  // The arm leaves the bumped phase off course: the result's own state is where the next
  // phase starts, so that junction does not close either.
  EXPECT_EQ(report.junction_angle_defect_visit, 3);
  EXPECT_GT(report.junction_angle_defect, 1e-3);
  // Open loop, the bump is never undone.
  EXPECT_LT(report.open_loop_waypoint_miss[1], 1e-5);
  for (std::size_t k = 2; k < report.open_loop_waypoint_miss.size(); ++k)
    EXPECT_GT(report.open_loop_waypoint_miss[k], 1e-3) << "visit " << k + 1;
  EXPECT_GT(report.open_loop_goal_miss, 1e-3);
}

// A small constant torque bias on both joints: within one phase (1 s) it moves the arm by
// about bias * t^2 / 2 times the inverse inertia, well inside the tolerance, but open loop
// over 30 s the drift builds up (quadratically at first) far beyond it. The default
// judgement passes the result; judged open loop it fails.
TEST(Verify, TorqueBiasDriftsOpenLoopButNotPerPhase) {
  Result result = long_horizon_result(6001);
  SampledTrajectory& traj = result.trajectory;
  for (std::size_t i = 0; i < traj.size(); ++i) {
    traj.tau1[i] += 1e-4;
    traj.tau2[i] -= 1e-4;
  }
  const VerifyOptions options;
  const VerifyReport report = verify_result(result, options);
  std::cout << "bias 1e-4 N m: per-phase miss " << report.max_waypoint_miss << " m, goal " << report.goal_miss
            << " m; open loop miss " << report.open_loop_max_waypoint_miss << " m (visit "
            << report.open_loop_worst_waypoint_visit << "), at visits 3 / 29: " << report.open_loop_waypoint_miss[2]
            << " / " << report.open_loop_waypoint_miss.back() << " m, goal " << report.open_loop_goal_miss << " m\n";
  for (const std::string& f : report.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(report.passed);
  EXPECT_LT(report.max_waypoint_miss, 0.5 * options.waypoint_tolerance);
  EXPECT_LT(report.goal_miss, 0.5 * options.goal_tolerance);
  EXPECT_GT(report.open_loop_max_waypoint_miss, 10.0 * options.waypoint_tolerance);
  EXPECT_GT(report.open_loop_goal_miss, 10.0 * options.goal_tolerance);
  EXPECT_GE(report.open_loop_max_waypoint_miss, 20.0 * report.max_waypoint_miss);
  // Per-visit: the open loop never misses less than the phase alone does (same first phase,
  // then the drift adds up), and its miss grows with time while the per-phase one does not.
  EXPECT_DOUBLE_EQ(report.open_loop_waypoint_miss[0], report.waypoint_miss[0]);
  for (std::size_t k = 1; k < report.waypoint_miss.size(); ++k)
    EXPECT_GE(report.open_loop_waypoint_miss[k], report.waypoint_miss[k]) << "visit " << k + 1;
  EXPECT_GT(report.open_loop_waypoint_miss.back(), 20.0 * report.open_loop_waypoint_miss[2]);  // measured: 56
  EXPECT_LT(report.waypoint_miss.back(), 3.0 * report.waypoint_miss[2]);  // measured: 0.9 times

  VerifyOptions open_loop;
  open_loop.replay = ReplayMode::OpenLoop;
  const VerifyReport judged_open = verify_result(result, open_loop);
  EXPECT_FALSE(judged_open.passed);
  EXPECT_EQ(judged_open.replay, ReplayMode::OpenLoop);
  EXPECT_DOUBLE_EQ(judged_open.max_waypoint_miss, report.open_loop_max_waypoint_miss);
  EXPECT_EQ(judged_open.worst_waypoint_id, report.open_loop_worst_waypoint_id);
  EXPECT_DOUBLE_EQ(judged_open.goal_miss, report.open_loop_goal_miss);
  EXPECT_EQ(judged_open.junction_angle_defect, 0.0);  // no phases, no junctions
  EXPECT_TRUE(any_failure_mentions(judged_open, "open-loop replay")) << judged_open.failures[0];
  EXPECT_TRUE(any_failure_mentions(judged_open, "goal"));
}

// Each phase after the first starts from the result's state at a passage time, which
// falls between samples. Cubic Hermite with the forward-dynamics acceleration as the slope
// of dq errs by O(dt^4); linear interpolation would err by O(dt^2).
TEST(Verify, PhaseStartStateIsHermiteInterpolated) {
  const LongMotion motion;
  struct Errors {
    double hermite = 0.0, linear = 0.0;
  };
  auto errors_at_passage_times = [&](int samples) {
    const Result result = long_horizon_result(samples);
    const SampledTrajectory& traj = result.trajectory;
    Errors e;
    for (double t : result.passage_times) {
      const ClosedFormMotion::Point exact = motion.at(t);
      const double truth[4] = {exact.q[0], exact.q[1], exact.qd[0], exact.qd[1]};
      const std::array<double, 4> x = sampled_state_at(traj, motion.model, t);
      // Linear interpolation between the two samples around t (it lies midway).
      const std::size_t i = static_cast<std::size_t>(std::upper_bound(traj.t.begin(), traj.t.end(), t) - traj.t.begin()) - 1;
      EXPECT_NEAR(t, 0.5 * (traj.t[i] + traj.t[i + 1]), 1e-9);
      const double w = (t - traj.t[i]) / (traj.t[i + 1] - traj.t[i]);
      const std::vector<double>* columns[4] = {&traj.q1, &traj.q2, &traj.dq1, &traj.dq2};
      for (int j = 0; j < 4; ++j) {
        const double linear = (1.0 - w) * (*columns[j])[i] + w * (*columns[j])[i + 1];
        e.hermite = std::max(e.hermite, std::abs(x[j] - truth[j]));
        e.linear = std::max(e.linear, std::abs(linear - truth[j]));
      }
    }
    return e;
  };
  const Errors coarse = errors_at_passage_times(601);   // dt = 0.05 s
  const Errors fine = errors_at_passage_times(1201);    // dt = 0.025 s
  std::cout << "start state at midway passage times, dt 0.05 / 0.025 s: Hermite " << coarse.hermite << " / "
            << fine.hermite << ", linear " << coarse.linear << " / " << fine.linear << "\n";
  EXPECT_LT(coarse.hermite, 1e-6);
  EXPECT_GT(coarse.linear, 100.0 * coarse.hermite);
  // The orders: halving dt divides the Hermite error by about 16, the linear one by 4.
  EXPECT_GT(coarse.hermite / fine.hermite, 12.0);
  EXPECT_GT(coarse.linear / fine.linear, 3.5);
  EXPECT_LT(coarse.linear / fine.linear, 4.5);

  // On a sample it is that sample, exactly; outside the range, the end sample.
  const Result result = long_horizon_result(601);
  const SampledTrajectory& traj = result.trajectory;
  const std::array<double, 4> at_sample = sampled_state_at(traj, motion.model, traj.t[200]);
  EXPECT_EQ(at_sample[0], traj.q1[200]);
  EXPECT_EQ(at_sample[1], traj.q2[200]);
  EXPECT_EQ(at_sample[2], traj.dq1[200]);
  EXPECT_EQ(at_sample[3], traj.dq2[200]);
  EXPECT_EQ(sampled_state_at(traj, motion.model, kLongTime + 1.0)[0], traj.q1.back());

  // verify_result starts its phases from this state: a phase of zero length (visits 5 and
  // 6 at the same passage time and place) ends where it starts, so its miss is the start
  // state's own error, in metres.
  Result twice = long_horizon_result(601);
  twice.passage_times[5] = twice.passage_times[4];
  place_waypoint(twice, 5, motion.position(twice.passage_times[4]));
  VerifyOptions loose;  // dt = 0.05 s is too coarse for the replay over whole phases
  loose.waypoint_tolerance = loose.goal_tolerance = 1.0;
  const VerifyReport report = verify_result(twice, loose);
  std::cout << "zero-length phase at dt 0.05 s: miss " << report.waypoint_miss[5] << " m\n";
  EXPECT_LT(report.waypoint_miss[5], 1e-6);
  EXPECT_LT(report.waypoint_miss[5], coarse.linear / 100.0);
}

// A result whose state jumps at a passage time, each phase still consistent with its own
// torques: from visit 3 on the joint-1 column is shifted by 0.01 rad (and the later
// waypoints and the goal with it). Joint 1 is cyclic in the dynamics of a horizontal arm
// (M and c depend on q2 and the speeds only), so the shifted motion needs the very same
// torques. Every phase then hits its waypoint; only the junction check sees the jump.
TEST(Verify, StateJumpBetweenPhasesFailsAtTheJunction) {
  const LongMotion motion;
  Result result = long_horizon_result(6001);
  SampledTrajectory& traj = result.trajectory;
  const double shift = 0.01;
  // Visit 3 moved onto a sample, so the jump lies exactly at the passage time.
  const std::size_t jump = static_cast<std::size_t>(std::lround(result.passage_times[2] / traj.t[1]));
  result.passage_times[2] = traj.t[jump];
  place_waypoint(result, 2, motion.position(traj.t[jump]));
  for (std::size_t i = jump; i < traj.size(); ++i) traj.q1[i] += shift;
  auto shifted_position = [&](double t) {
    const Vec2 q = motion.at(t).q;
    return motion.model.forward_kinematics({q[0] + shift, q[1]});
  };
  for (std::size_t k = 3; k < result.order.size(); ++k) place_waypoint(result, k, shifted_position(result.passage_times[k]));
  result.instance.goal = shifted_position(kLongTime);

  const VerifyReport report = verify_result(result, VerifyOptions{});
  std::cout << "state jump of 0.01 rad at visit 3: per-phase miss " << report.max_waypoint_miss << " m, junction "
            << report.junction_angle_defect << " rad at visit " << report.junction_angle_defect_visit
            << "; open loop miss " << report.open_loop_max_waypoint_miss << " m\n";
  EXPECT_FALSE(report.passed);
  EXPECT_LT(report.max_waypoint_miss, 1e-5);  // every phase on its own is fine
  EXPECT_LT(report.goal_miss, 1e-5);
  EXPECT_NEAR(report.junction_angle_defect, shift, 1e-5);
  EXPECT_EQ(report.junction_angle_defect_visit, 3);
  EXPECT_LT(report.junction_speed_defect, 1e-4);  // the speeds do not jump
  ASSERT_EQ(report.failures.size(), 1u);
  const std::string named = "At waypoint " + std::to_string(result.order[2]) + " (visit 3";
  EXPECT_TRUE(any_failure_mentions(report, named)) << report.failures[0];
  // Open loop the arm never jumps, so it misses every later waypoint by about the shift.
  EXPECT_GT(report.open_loop_waypoint_miss[3], 0.5 * shift);
}

}  // namespace
}  // namespace multigoal
