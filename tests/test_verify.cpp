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

#include "solve/fixed_order_solver.hpp"
#include "solve/verify.hpp"

namespace multigoal {
namespace {

constexpr double kFinalTime = 4.0;

// q(t) = q0 + delta * s(u) + bulge * b(u), u = t / T, with the quintic blend s (zero
// slope and curvature at both ends) and the bump b (zero at both ends, peak 1 at u = 1/2).
// Both have zero slope at u = 0 and u = 1, so the arm starts and ends at rest.
struct ClosedFormMotion {
  ClosedFormMotion() = default;
  explicit ClosedFormMotion(const RobotParams& robot) : model(robot) {}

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
// except one, which sits exactly on a sample. The motion's torques are those of `robot`,
// which the instance carries. `times`: the sample times, from 0 to kFinalTime.
Result closed_form_result_at(const std::vector<double>& times, const RobotParams& robot = {}) {
  const ClosedFormMotion motion(robot);
  Result result;
  result.instance.robot = robot;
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
  for (double t : times) {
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

Result closed_form_result(int samples, const RobotParams& robot = {}) {
  std::vector<double> times;
  for (int i = 0; i < samples; ++i) times.push_back(kFinalTime * i / (samples - 1));
  return closed_form_result_at(times, robot);
}

// Every failure sentence, for assertion messages (safe when there is none).
std::string failures_text(const VerifyReport& report) {
  std::string text;
  for (const std::string& f : report.failures) text += "\n  " + f;
  return report.failures.empty() ? "(no failure)" : text;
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
  EXPECT_TRUE(any_failure_mentions(report, "Waypoint 5")) << failures_text(report);
}

TEST(Verify, WrongReportedEnergyFails) {
  Result result = closed_form_result(2001);
  result.energy *= 1.05;
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.passed);
  EXPECT_NEAR(report.energy_relative_error, 0.05 / 1.05, 1e-5);
  ASSERT_EQ(report.failures.size(), 1u);
  EXPECT_TRUE(any_failure_mentions(report, "energy")) << failures_text(report);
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
  EXPECT_TRUE(any_failure_mentions(report, named)) << failures_text(report);
  EXPECT_TRUE(any_failure_mentions(report, "1 of 29 visits")) << failures_text(report);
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
  EXPECT_TRUE(any_failure_mentions(judged_open, "open-loop replay")) << failures_text(judged_open);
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
  EXPECT_TRUE(any_failure_mentions(report, named)) << failures_text(report);
  // Open loop the arm never jumps, so it misses every later waypoint by about the shift.
  EXPECT_GT(report.open_loop_waypoint_miss[3], 0.5 * shift);
}


// ---------------------------------------------------------------------------------------
// Gravity and friction: the replay runs the full dynamics of the result's robot.

// An arm in a vertical plane, with viscous and (smoothed) Coulomb friction in both joints.
RobotParams heavy_robot() {
  RobotParams robot;
  robot.gravity = 9.81;
  robot.friction.viscous = {0.2, 0.1};
  robot.friction.coulomb = {0.3, 0.15};
  robot.friction.coulomb_smoothing = 0.01;
  return robot;
}

// The peak over the samples of |column|, and the sample index where it is.
std::pair<double, std::size_t> peak_of(const std::vector<double>& column) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < column.size(); ++i)
    if (std::abs(column[i]) > std::abs(column[at])) at = i;
  return {std::abs(column[at]), at};
}

TEST(Verify, GravityAndFrictionMotionPasses) {
  const Result result = closed_form_result(2001, heavy_robot());
  // The torques do carry gravity and friction: the horizontal frictionless arm's differ
  // from them by far more than the tolerances could hide.
  const Result horizontal = closed_form_result(2001);
  double difference = 0.0;
  for (std::size_t i = 0; i < result.trajectory.size(); ++i)
    difference = std::max(difference, std::abs(result.trajectory.tau1[i] - horizontal.trajectory.tau1[i]));
  EXPECT_GT(difference, 5.0);  // [N m]; gravity alone holds about 9.81 * (0.5 + 1 + 0.5) cos(q1)

  const VerifyReport report = verify_result(result, VerifyOptions{});
  std::cout << "gravity 9.81 + friction, 2001 samples: max waypoint miss " << report.max_waypoint_miss
            << " m, goal miss " << report.goal_miss << " m, final speed " << report.final_speed
            << " rad/s, junctions " << report.junction_angle_defect << " rad / " << report.junction_speed_defect
            << " rad/s, energy relative error " << report.energy_relative_error << "; open loop miss "
            << report.open_loop_max_waypoint_miss << " m\n";
  for (const std::string& f : report.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(report.passed);
  EXPECT_LT(report.max_waypoint_miss, 1e-4);
  EXPECT_LT(report.goal_miss, 1e-4);
  EXPECT_LT(report.final_speed, 1e-3);
  EXPECT_LT(report.junction_angle_defect, 1e-4);
  EXPECT_LT(report.junction_speed_defect, 1e-3);
  // Open loop, gravity makes the arm swinging up unstable: the small error of the first
  // phase (the same in both replays) grows about tenfold per phase (measured: 1.2e-5 m at
  // visit 1, 0.30 m at visit 5). Information only, as ever.
  // Under gravity the per-phase replay restarts every 0.25 s by default; replayed in whole
  // phases, its first phase is the open loop's.
  EXPECT_EQ(report.shooting_interval, 0.25);
  EXPECT_LT(report.shooting_angle_defect, 1e-4);
  EXPECT_LT(report.shooting_speed_defect, 1e-3);
  VerifyOptions whole_phases;
  whole_phases.shooting_interval = 1e6;
  const VerifyReport whole = verify_result(result, whole_phases);
  EXPECT_EQ(whole.shooting_angle_defect, 0.0);
  EXPECT_DOUBLE_EQ(report.open_loop_waypoint_miss[0], whole.waypoint_miss[0]);
  EXPECT_GT(report.open_loop_waypoint_miss[4], 100.0 * report.open_loop_waypoint_miss[1]);
}

// A long phase under gravity: replayed whole, an error of the samples grows with the arm's
// instability until the goal is missed; restarted every 0.25 s, the replay follows the
// motion. Without gravity nothing restarts by default.
TEST(Verify, ShootingIntervalRestartsLongPhasesUnderGravityOnly) {
  const Result result = closed_form_result(2001, heavy_robot());
  const VerifyReport automatic = verify_result(result, VerifyOptions{});
  VerifyOptions whole_phases;
  whole_phases.shooting_interval = 1e6;
  const VerifyReport whole = verify_result(result, whole_phases);
  EXPECT_GT(automatic.shooting_interval, 0.0);
  EXPECT_LE(automatic.max_waypoint_miss, whole.max_waypoint_miss);
  Result horizontal = result;
  horizontal.instance.robot.gravity = 0.0;
  EXPECT_EQ(verify_result(horizontal, VerifyOptions{}).shooting_interval, 0.0);
}

// The same samples judged against another robot: the replay goes elsewhere.
TEST(Verify, SameSamplesAgainstAnotherRobotFail) {
  const Result result = closed_form_result(2001, heavy_robot());
  struct Case {
    const char* name;
    RobotParams robot;
  };
  std::vector<Case> cases;
  cases.push_back({"gravity 0", heavy_robot()});
  cases.back().robot.gravity = 0.0;
  cases.push_back({"no friction", heavy_robot()});
  cases.back().robot.friction = Friction{};
  cases.push_back({"Coulomb friction halved", heavy_robot()});
  cases.back().robot.friction.coulomb = {0.15, 0.075};
  cases.push_back({"viscous friction 0", heavy_robot()});
  cases.back().robot.friction.viscous = {0.0, 0.0};
  for (const Case& c : cases) {
    Result judged = result;
    judged.instance.robot = c.robot;
    const VerifyReport report = verify_result(judged, VerifyOptions{});
    std::cout << c.name << ": max waypoint miss " << report.max_waypoint_miss << " m, goal miss "
              << report.goal_miss << " m\n";
    EXPECT_FALSE(report.passed) << c.name;
    // Restarted every 0.25 s under gravity, the replay fails where it first drifts: at a
    // waypoint or inside a phase.
    EXPECT_GT(std::max(report.max_waypoint_miss, report.shooting_angle_defect), 1e-3) << c.name;
    EXPECT_TRUE(any_failure_mentions(report, "Waypoint") || any_failure_mentions(report, "Inside a phase")) << c.name;
  }
}

// ---------------------------------------------------------------------------------------
// Limits.

// heavy_robot() with every limit `margin` times beyond what the motion of `result` needs:
// torque and speed limits margin times the sampled peaks, position ranges widened on both
// sides by (margin - 1) times the range the samples cover.
RobotParams robot_with_limits(const Result& result, double margin) {
  RobotParams robot = result.instance.robot;
  const SampledTrajectory& traj = result.trajectory;
  robot.limits.torque = {margin * peak_of(traj.tau1).first, margin * peak_of(traj.tau2).first};
  robot.limits.speed = {margin * peak_of(traj.dq1).first, margin * peak_of(traj.dq2).first};
  const std::vector<double>* q[2] = {&traj.q1, &traj.q2};
  for (int j = 0; j < 2; ++j) {
    const auto [lo, hi] = std::minmax_element(q[j]->begin(), q[j]->end());
    const double pad = (margin - 1.0) * (*hi - *lo);
    robot.limits.position_lower[j] = *lo - pad;
    robot.limits.position_upper[j] = *hi + pad;
  }
  return robot;
}

TEST(Verify, WithinLimitsPasses) {
  Result result = closed_form_result(2001, heavy_robot());
  result.instance.robot = robot_with_limits(result, 1.05);
  const VerifyReport report = verify_result(result, VerifyOptions{});
  for (const std::string& f : report.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(report.passed);
  ASSERT_TRUE(report.torque_limit && report.speed_limit && report.position_limit);
  for (const LimitCheck* c : {&*report.torque_limit, &*report.speed_limit, &*report.position_limit}) {
    EXPECT_TRUE(c->passed);
    EXPECT_EQ(c->violation, 0.0);
    EXPECT_EQ(c->relative_violation, 0.0);
    EXPECT_GE(c->joint, 1);
    EXPECT_LE(c->joint, 2);
    EXPECT_LT(c->share_used, 1.0);
  }
  // Every joint's limit is 1.05 times its peak: 1/1.05 of it used. The worst point is the
  // peak itself, a sample for the torque (the replay has none of its own).
  EXPECT_NEAR(report.torque_limit->share_used, 1.0 / 1.05, 1e-12);
  EXPECT_EQ(report.torque_limit->source, LimitSource::Samples);
  const int j = report.torque_limit->joint;
  const auto [peak, at] = peak_of(j == 1 ? result.trajectory.tau1 : result.trajectory.tau2);
  EXPECT_DOUBLE_EQ(std::abs(report.torque_limit->value), peak);
  EXPECT_DOUBLE_EQ(report.torque_limit->time, result.trajectory.t[at]);
  EXPECT_DOUBLE_EQ(report.torque_limit->upper, result.instance.robot.limits.torque[j - 1]);
  EXPECT_DOUBLE_EQ(report.torque_limit->lower, -result.instance.robot.limits.torque[j - 1]);
  // The speed may peak a little higher between two samples, in the replay.
  EXPECT_NEAR(report.speed_limit->share_used, 1.0 / 1.05, 1e-5);
  // Each range is the samples' span r widened by 0.05 r on both sides: at the extreme
  // sample |q - centre| = r/2, of a half range 0.55 r.
  EXPECT_NEAR(report.position_limit->share_used, 0.5 / 0.55, 1e-5);
  EXPECT_DOUBLE_EQ(report.peak_torque[0], peak_of(result.trajectory.tau1).first);
  EXPECT_DOUBLE_EQ(report.peak_torque[1], peak_of(result.trajectory.tau2).first);
  EXPECT_DOUBLE_EQ(report.peak_speed[0], peak_of(result.trajectory.dq1).first);
  EXPECT_DOUBLE_EQ(report.peak_speed[1], peak_of(result.trajectory.dq2).first);
}

TEST(Verify, TorqueOverItsLimitByOnePercentFails) {
  Result result = closed_form_result(2001, heavy_robot());
  const auto [peak, at] = peak_of(result.trajectory.tau2);
  result.instance.robot.limits.torque = {kNoLimit, peak / 1.01};
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.passed);
  ASSERT_EQ(report.failures.size(), 1u);
  EXPECT_TRUE(any_failure_mentions(report, "torque limit")) << failures_text(report);
  EXPECT_TRUE(any_failure_mentions(report, "joint 2")) << failures_text(report);
  ASSERT_TRUE(report.torque_limit.has_value());
  EXPECT_FALSE(report.speed_limit.has_value());
  EXPECT_FALSE(report.position_limit.has_value());
  const LimitCheck& c = *report.torque_limit;
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.joint, 2);
  EXPECT_EQ(c.source, LimitSource::Samples);
  EXPECT_DOUBLE_EQ(c.time, result.trajectory.t[at]);
  EXPECT_NEAR(c.relative_violation, 0.01, 1e-12);
  EXPECT_NEAR(c.violation, peak - peak / 1.01, 1e-12);
  EXPECT_NEAR(c.share_used, 1.01, 1e-12);

  // Within a looser tolerance it passes; just under the limit it passes by default.
  VerifyOptions loose;
  loose.limit_relative_tolerance = 0.02;
  EXPECT_TRUE(verify_result(result, loose).passed);
  result.instance.robot.limits.torque = {kNoLimit, peak * 1.0001};
  const VerifyReport within = verify_result(result, VerifyOptions{});
  EXPECT_TRUE(within.passed);
  EXPECT_EQ(within.torque_limit->violation, 0.0);

  // The worst is the largest relative violation, the judged figure: joint 1 over by 0.5 %
  // of a larger torque is more N m over, but joint 2's 1 % is worse.
  const double peak1 = peak_of(result.trajectory.tau1).first;
  result.instance.robot.limits.torque = {peak1 / 1.005, peak / 1.01};
  ASSERT_GT(peak1 - peak1 / 1.005, peak - peak / 1.01);
  const VerifyReport both = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(both.passed);
  EXPECT_EQ(both.torque_limit->joint, 2);
  EXPECT_NEAR(both.torque_limit->relative_violation, 0.01, 1e-12);
}

TEST(Verify, SpeedAndPositionLimitsOnTheSamplesFail) {
  const Result base = closed_form_result(2001, heavy_robot());
  {
    Result result = base;
    const double peak = peak_of(result.trajectory.dq1).first;
    result.instance.robot.limits.speed = {peak / 1.01, kNoLimit};
    const VerifyReport report = verify_result(result, VerifyOptions{});
    EXPECT_FALSE(report.passed);
    ASSERT_EQ(report.failures.size(), 1u);
    EXPECT_TRUE(any_failure_mentions(report, "speed limit")) << failures_text(report);
    ASSERT_TRUE(report.speed_limit.has_value());
    EXPECT_FALSE(report.torque_limit.has_value());
    EXPECT_EQ(report.speed_limit->joint, 1);
    // At least the samples' 1 %; the replay may find the peak a little higher between two.
    EXPECT_NEAR(report.speed_limit->relative_violation, 0.01, 1e-4);
    EXPECT_GE(report.speed_limit->relative_violation, 0.01 - 1e-12);
  }
  {
    // Joint 2's range cut 2 % of its width below the highest sample.
    Result result = base;
    const auto [lo, hi] = std::minmax_element(result.trajectory.q2.begin(), result.trajectory.q2.end());
    const double width = *hi - *lo;
    const double upper = *hi - 0.02 * width;
    result.instance.robot.limits.position_lower = {-kNoLimit, *lo};
    result.instance.robot.limits.position_upper = {kNoLimit, upper};
    const VerifyReport report = verify_result(result, VerifyOptions{});
    EXPECT_FALSE(report.passed);
    ASSERT_EQ(report.failures.size(), 1u);
    EXPECT_TRUE(any_failure_mentions(report, "position limit")) << failures_text(report);
    ASSERT_TRUE(report.position_limit.has_value());
    const LimitCheck& c = *report.position_limit;
    EXPECT_EQ(c.joint, 2);
    EXPECT_NEAR(c.violation, 0.02 * width, 1e-5);
    // Relative to the range width, upper - lo = 0.98 width.
    EXPECT_NEAR(c.relative_violation, 0.02 / 0.98, 1e-5);
    EXPECT_DOUBLE_EQ(c.lower, *lo);
    EXPECT_DOUBLE_EQ(c.upper, upper);
    EXPECT_GT(c.share_used, 1.0);
  }
  {
    // Below the lower bound, on a joint whose range is half-open: per 1 rad.
    Result result = base;
    const double lowest = *std::min_element(result.trajectory.q1.begin(), result.trajectory.q1.end());
    result.instance.robot.limits.position_lower = {lowest + 0.01, -kNoLimit};
    const VerifyReport report = verify_result(result, VerifyOptions{});
    EXPECT_FALSE(report.passed);
    EXPECT_TRUE(any_failure_mentions(report, "position limit"));
    ASSERT_TRUE(report.position_limit.has_value());
    EXPECT_EQ(report.position_limit->joint, 1);
    EXPECT_NEAR(report.position_limit->violation, 0.01, 1e-6);
    EXPECT_NEAR(report.position_limit->relative_violation, 0.01, 1e-6);
    EXPECT_EQ(report.position_limit->share_used, 0.0);  // no closed range
  }
}


// Sample times every 2 ms, but none within `half` of `centre` (samples at both ends of
// the gap): a peak there lies between two samples, 2 * half apart.
std::vector<double> times_with_gap(double centre, double half) {
  std::vector<double> times = {centre - half, centre + half};
  for (int i = 0; i < 2001; ++i) {
    const double t = kFinalTime * i / 2000;
    if (std::abs(t - centre) >= half) times.push_back(t);
  }
  std::sort(times.begin(), times.end());
  return times;
}

// Limits that the samples keep but the motion leaves between two of them: only the replay
// sees it. The wide gap costs the replay accuracy near it (1 to 2 cm at the next
// waypoint), so the waypoint and junction tolerances are loosened: the limit is what fails.
TEST(Verify, LimitsLeftBetweenTwoSamplesFail) {
  VerifyOptions options;
  options.waypoint_tolerance = 0.1;
  options.junction_angle_tolerance = options.junction_speed_tolerance = 1.0;
  {
    // Joint 1 is fastest at t = 1.37386 s (|qd1| = 0.47452 rad/s); samples 0.2 s apart
    // around it see at most 0.47181.
    const double centre = 1.37386, half = 0.1;
    Result result = closed_form_result_at(times_with_gap(centre, half), heavy_robot());
    const double sampled = peak_of(result.trajectory.dq1).first;
    const double limit = 1.002 * sampled;
    result.instance.robot.limits.speed = {limit, kNoLimit};
    const VerifyReport report = verify_result(result, options);
    std::cout << "speed peak between samples: sampled " << sampled << ", limit " << limit << ", replay "
              << report.speed_limit->value << " rad/s at t = " << report.speed_limit->time << " s\n";
    EXPECT_FALSE(report.passed);
    ASSERT_EQ(report.failures.size(), 1u) << failures_text(report);
    EXPECT_TRUE(any_failure_mentions(report, "speed limit")) << failures_text(report);
    EXPECT_TRUE(any_failure_mentions(report, "per-phase replay")) << failures_text(report);
    const LimitCheck& c = *report.speed_limit;
    EXPECT_EQ(c.source, LimitSource::Replay);
    EXPECT_EQ(c.joint, 1);
    EXPECT_GT(c.time, centre - half);
    EXPECT_LT(c.time, centre + half);
    EXPECT_NEAR(c.value, ClosedFormMotion(heavy_robot()).at(centre).qd[0], 1e-3);
    EXPECT_GT(c.relative_violation, 2e-3);  // measured: 0.0038
    EXPECT_NEAR(c.violation, c.value - limit, 1e-15);

    // Judged by the samples alone it would pass: every sample is within the limit.
    for (double qd : result.trajectory.dq1) EXPECT_LE(std::abs(qd), limit);
  }
  {
    // Joint 1 peaks at t = 2.96125 s (q1 = 0.34571 rad); samples 0.3 s apart around it see
    // at most 0.34176.
    const double centre = 2.96125, half = 0.15;
    Result result = closed_form_result_at(times_with_gap(centre, half), heavy_robot());
    const std::vector<double>& q1 = result.trajectory.q1;
    const double lowest = *std::min_element(q1.begin(), q1.end());
    const double highest = *std::max_element(q1.begin(), q1.end());
    result.instance.robot.limits.position_lower = {lowest - 0.001, -kNoLimit};
    result.instance.robot.limits.position_upper = {highest + 0.001, kNoLimit};
    const VerifyReport report = verify_result(result, options);
    std::cout << "position peak between samples: sampled " << highest << ", upper " << highest + 0.001
              << ", replay " << report.position_limit->value << " rad at t = " << report.position_limit->time
              << " s\n";
    EXPECT_FALSE(report.passed);
    ASSERT_EQ(report.failures.size(), 1u) << failures_text(report);
    EXPECT_TRUE(any_failure_mentions(report, "position limit")) << failures_text(report);
    const LimitCheck& c = *report.position_limit;
    EXPECT_EQ(c.source, LimitSource::Replay);
    EXPECT_EQ(c.joint, 1);
    EXPECT_GT(c.time, centre - half);
    EXPECT_LT(c.time, centre + half);
    EXPECT_NEAR(c.value, ClosedFormMotion(heavy_robot()).at(centre).q[0], 1e-3);
    EXPECT_NEAR(c.violation, c.value - (highest + 0.001), 1e-15);
    EXPECT_NEAR(c.relative_violation, c.violation / (highest - lowest + 0.002), 1e-15);
    EXPECT_GT(c.relative_violation, 2e-3);  // measured: 0.0027
    EXPECT_GT(c.share_used, 1.0);
  }
}

// A result may start a whole turn from the inverse kinematics' angles (position limits can
// ask for it): the same pose, so the replay starts there too and the phases join.
TEST(Verify, ResultAWholeTurnAwayFromTheInverseKinematicsPasses) {
  Result result = closed_form_result(2001, heavy_robot());
  for (double& q : result.trajectory.q1) q += 2.0 * M_PI;
  result.instance.robot = robot_with_limits(result, 1.05);
  ASSERT_GT(result.instance.robot.limits.position_lower[0], M_PI);  // the IK's q1 is outside
  const VerifyReport report = verify_result(result, VerifyOptions{});
  for (const std::string& f : report.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(report.passed);
  EXPECT_LT(report.junction_angle_defect, 1e-4);
  ASSERT_TRUE(report.position_limit.has_value());
  EXPECT_EQ(report.position_limit->violation, 0.0);
}

TEST(Verify, NoLimitsReportsAnEmptyLimitsObjectAndThePeaks) {
  const Result result = closed_form_result(2001, heavy_robot());
  const VerifyReport report = verify_result(result, VerifyOptions{});
  EXPECT_FALSE(report.torque_limit || report.speed_limit || report.position_limit);
  const nlohmann::json j = verify_report_to_json(report);
  ASSERT_TRUE(j.contains("limits"));
  EXPECT_TRUE(j.at("limits").is_object());
  EXPECT_TRUE(j.at("limits").empty());
  ASSERT_EQ(j.at("peak_torque").size(), 2u);
  ASSERT_EQ(j.at("peak_speed").size(), 2u);
  const SampledTrajectory& traj = result.trajectory;
  EXPECT_DOUBLE_EQ(j.at("peak_torque")[0].get<double>(), peak_of(traj.tau1).first);
  EXPECT_DOUBLE_EQ(j.at("peak_torque")[1].get<double>(), peak_of(traj.tau2).first);
  EXPECT_DOUBLE_EQ(j.at("peak_speed")[0].get<double>(), peak_of(traj.dq1).first);
  EXPECT_DOUBLE_EQ(j.at("peak_speed")[1].get<double>(), peak_of(traj.dq2).first);
  EXPECT_GT(j.at("peak_torque")[0].get<double>(), 10.0);  // holding the arm against gravity
  EXPECT_DOUBLE_EQ(j.at("tolerances").at("limit_relative_tolerance").get<double>(), 1e-3);
}

TEST(Verify, LimitsJsonHasEveryKindAndField) {
  Result result = closed_form_result(2001, heavy_robot());
  result.instance.robot = robot_with_limits(result, 1.05);
  result.instance.robot.limits.torque[0] = peak_of(result.trajectory.tau1).first / 1.01;  // over, joint 1
  VerifyOptions options;
  options.limit_relative_tolerance = 5e-3;
  const nlohmann::json j = verify_report_to_json(verify_result(result, options));
  EXPECT_FALSE(j.at("passed").get<bool>());
  ASSERT_EQ(j.at("failures").size(), 1u);
  const nlohmann::json& limits = j.at("limits");
  ASSERT_EQ(limits.size(), 3u);
  for (const char* kind : {"torque", "speed", "position"}) {
    ASSERT_TRUE(limits.contains(kind)) << kind;
    for (const char* key : {"passed", "violation", "relative_violation", "joint", "time", "source", "value",
                            "share_used"})
      EXPECT_TRUE(limits.at(kind).contains(key)) << kind << "." << key;
  }
  EXPECT_TRUE(limits.at("torque").contains("limit"));
  EXPECT_TRUE(limits.at("speed").contains("limit"));
  EXPECT_TRUE(limits.at("position").contains("lower"));
  EXPECT_TRUE(limits.at("position").contains("upper"));
  EXPECT_FALSE(limits.at("torque").at("passed").get<bool>());
  EXPECT_EQ(limits.at("torque").at("joint").get<int>(), 1);
  EXPECT_EQ(limits.at("torque").at("source").get<std::string>(), "samples");
  EXPECT_NEAR(limits.at("torque").at("relative_violation").get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(limits.at("torque").at("share_used").get<double>(), 1.01, 1e-12);
  EXPECT_DOUBLE_EQ(limits.at("torque").at("limit").get<double>(), result.instance.robot.limits.torque[0]);
  EXPECT_TRUE(limits.at("speed").at("passed").get<bool>());
  EXPECT_TRUE(limits.at("position").at("passed").get<bool>());
  EXPECT_EQ(limits.at("position").at("violation").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j.at("tolerances").at("limit_relative_tolerance").get<double>(), 5e-3);

  // The option: its flag, its range.
  bool found = false;
  for (const auto& e : verify_option_table().entries())
    if (e.spec.key == "limit_relative_tolerance") found = e.spec.flag == "--limit-tol";
  EXPECT_TRUE(found);
  VerifyOptions negative;
  negative.limit_relative_tolerance = -1e-3;
  EXPECT_THROW(verify_result(result, negative), InputError);
  EXPECT_EQ(VerifyOptions{}.to_json().at("limit_relative_tolerance").get<double>(), 1e-3);
}

// The automatic energy tolerance follows the accuracy the mesh refinement reached, so an
// energy edited by a tenth of a percent (or the 0.8% that once passed) fails, while the
// solver's own energy passes with room.
TEST(Verify, EnergyToleranceFollowsTheMeshAccuracy) {
  const Instance instance = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json");
  const Result solved = solve_fixed_order(instance, instance.reference_orders.at("paper-multistart"), FixedOrderOptions{});
  ASSERT_TRUE(is_accurate(solved.status)) << to_string(solved.status);
  const VerifyReport own = verify_result(solved, VerifyOptions{});
  EXPECT_TRUE(own.passed) << failures_text(own);
  EXPECT_EQ(own.energy_tolerance_source, "automatic");
  ASSERT_TRUE(solved.solver.mesh);
  const double mesh_tol = solved.solver.mesh->tolerance;
  EXPECT_GE(own.energy_mesh_part, 2.0 * mesh_tol);
  EXPECT_GT(own.energy_quadrature_part, 0.0);
  EXPECT_LT(own.energy_tolerance, 1e-3);
  EXPECT_LT(own.energy_relative_error, 0.5 * own.energy_tolerance);
  std::cout << "LIN-12A: energy error " << own.energy_relative_error << ", tolerance " << own.energy_tolerance
            << " (mesh " << own.energy_mesh_part << " + quadrature " << own.energy_quadrature_part << ")\n";
  for (double edit : {1e-3, 8e-3, -1e-3}) {
    Result edited = solved;
    edited.energy *= 1.0 - edit;
    const VerifyReport r = verify_result(edited, VerifyOptions{});
    EXPECT_FALSE(r.passed) << "an energy edited by " << edit;
    EXPECT_TRUE(any_failure_mentions(r, "energy")) << failures_text(r);
  }
  // A uniform mesh was held to no tolerance: the 1% of old.
  Result uniform = solved;
  uniform.solver.mesh->outcome = MeshOutcome::Off;
  const VerifyReport u = verify_result(uniform, VerifyOptions{});
  EXPECT_EQ(u.energy_tolerance, 1e-2);
  EXPECT_NE(u.energy_tolerance_source.find("uniform"), std::string::npos) << u.energy_tolerance_source;
  // A tolerance given is used as given.
  Result edited = solved;
  edited.energy *= 1.0 - 1e-3;
  VerifyOptions loose;
  loose.energy_relative_tolerance = 1e-2;
  const VerifyReport r = verify_result(edited, loose);
  EXPECT_TRUE(r.passed) << failures_text(r);
  EXPECT_EQ(r.energy_tolerance_source, "given");
  EXPECT_EQ(r.energy_tolerance, 1e-2);
}

}  // namespace
}  // namespace multigoal
