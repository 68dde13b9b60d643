#include "verify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace multigoal {

namespace {

// (q1, q2, qd1, qd2)
using State = std::array<double, 4>;

template <typename... Args>
std::string format(const char* pattern, Args... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

void check_options(const VerifyOptions& options) {
  if (options.substeps < 1)
    throw InputError("verify: substeps must be at least 1, got " + std::to_string(options.substeps));
  const double tolerances[] = {options.waypoint_tolerance, options.goal_tolerance,
                               options.final_speed_tolerance, options.energy_relative_tolerance};
  for (double tol : tolerances)
    if (!(tol >= 0.0)) throw InputError("verify: tolerances must be non-negative numbers");
}

void check_result(const Result& result) {
  if (!has_solution(result.status))
    throw InputError(std::string("verify: result status '") + to_string(result.status) +
                     "' carries no solution to check");
  const double t_final = result.instance.t_final;
  if (!(std::isfinite(t_final) && t_final > 0.0))
    throw InputError("verify: instance t_final must be a positive number");

  const SampledTrajectory& traj = result.trajectory;
  const std::size_t n = traj.t.size();
  if (n == 0) throw InputError("verify: result has no trajectory");
  if (n < 2) throw InputError("verify: trajectory needs at least 2 samples, got 1");
  const std::pair<const char*, const std::vector<double>*> columns[] = {
      {"t", &traj.t},       {"q1", &traj.q1},     {"q2", &traj.q2},    {"dq1", &traj.dq1},
      {"dq2", &traj.dq2},   {"tau1", &traj.tau1}, {"tau2", &traj.tau2}};
  for (const auto& [name, values] : columns) {
    if (values->size() != n)
      throw InputError(std::string("verify: trajectory.") + name + " has " +
                       std::to_string(values->size()) + " samples but trajectory.t has " +
                       std::to_string(n));
    if (!all_finite(*values))
      throw InputError(std::string("verify: trajectory.") + name + " has a non-finite value");
  }
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (!(traj.t[i + 1] > traj.t[i]))
      throw InputError("verify: trajectory.t is not strictly increasing at sample " +
                       std::to_string(i + 1));
  const double slack = 1e-9 * t_final;
  if (std::abs(traj.t.front()) > slack || std::abs(traj.t.back() - t_final) > slack)
    throw InputError(format("verify: trajectory.t spans [%.12g, %.12g] instead of [0, %.12g]",
                            traj.t.front(), traj.t.back(), t_final));

  if (result.passage_times.size() != result.order.size())
    throw InputError("verify: " + std::to_string(result.passage_times.size()) +
                     " passage times for " + std::to_string(result.order.size()) + " visits");
  // A visit order is only a solution when it visits every waypoint exactly once.
  std::set<int> known_ids, seen_ids;
  for (const Waypoint& w : result.instance.waypoints) known_ids.insert(w.id);
  for (int id : result.order) {
    if (!known_ids.count(id))
      throw InputError("verify: order names waypoint " + std::to_string(id) +
                       ", which the instance does not have");
    if (!seen_ids.insert(id).second)
      throw InputError("verify: order visits waypoint " + std::to_string(id) + " twice");
  }
  if (seen_ids.size() != known_ids.size())
    throw InputError("verify: order visits " + std::to_string(seen_ids.size()) + " of the " +
                     std::to_string(known_ids.size()) + " waypoints");
  for (std::size_t k = 0; k < result.passage_times.size(); ++k) {
    const double tk = result.passage_times[k];
    if (!(std::isfinite(tk) && tk >= -slack && tk <= t_final + slack))
      throw InputError(format("verify: passage time %.12g lies outside [0, %.12g]", tk, t_final));
    if (k > 0 && tk < result.passage_times[k - 1])
      throw InputError("verify: passage times decrease at visit " + std::to_string(k + 1));
  }
}

const Waypoint& waypoint_with_id(const Instance& instance, int id) {
  for (const Waypoint& w : instance.waypoints)
    if (w.id == id) return w;
  throw InputError("verify: unknown waypoint id " + std::to_string(id));  // checked before
}

// Replays the torque samples from rest at the start configuration. Within one sample
// interval the torque is linear in time, so RK4 sees a smooth right-hand side as long as
// no step crosses a sample time; steps are also cut at every passage time, so the state
// there is integrated, not interpolated.
class Replay {
 public:
  Replay(const RobotModel& model, const SampledTrajectory& traj, int substeps)
      : model_(model), traj_(traj), substeps_(substeps) {}

  // Returns the state at every time in `stop_times` (non-decreasing, inside the sample
  // range) and, as the last element, the state at the final sample.
  std::vector<State> run(const State& start, const std::vector<double>& stop_times) const {
    std::vector<State> states;
    states.reserve(stop_times.size() + 1);
    State x = start;
    std::size_t next_stop = 0;
    for (std::size_t i = 0; i + 1 < traj_.size(); ++i) {
      double piece_start = traj_.t[i];
      const double interval_end = traj_.t[i + 1];
      while (next_stop < stop_times.size() && stop_times[next_stop] <= interval_end) {
        const double stop = stop_times[next_stop];
        if (stop > piece_start) {
          x = integrate(x, i, piece_start, stop);
          piece_start = stop;
        }
        states.push_back(x);
        ++next_stop;
      }
      if (interval_end > piece_start) x = integrate(x, i, piece_start, interval_end);
    }
    states.push_back(x);
    return states;
  }

 private:
  Vec2 torque(std::size_t interval, double time) const {
    const double t0 = traj_.t[interval], t1 = traj_.t[interval + 1];
    const double w = (time - t0) / (t1 - t0);
    return {(1.0 - w) * traj_.tau1[interval] + w * traj_.tau1[interval + 1],
            (1.0 - w) * traj_.tau2[interval] + w * traj_.tau2[interval + 1]};
  }

  State rate(const State& x, const Vec2& tau) const {
    const Vec2 qdd = model_.forward_dynamics({x[0], x[1]}, {x[2], x[3]}, tau);
    return {x[2], x[3], qdd[0], qdd[1]};
  }

  static State add_scaled(const State& x, double h, const State& k) {
    return {x[0] + h * k[0], x[1] + h * k[1], x[2] + h * k[2], x[3] + h * k[3]};
  }

  // `substeps` classical RK4 steps from `from` to `to`, both inside sample interval `interval`.
  State integrate(State x, std::size_t interval, double from, double to) const {
    for (int s = 0; s < substeps_; ++s) {
      // Step ends computed from the piece ends so the last one lands exactly on `to`.
      const double t0 = from + (to - from) * s / substeps_;
      const double t1 = (s + 1 == substeps_) ? to : from + (to - from) * (s + 1) / substeps_;
      const double h = t1 - t0;
      const Vec2 tau_mid = torque(interval, t0 + 0.5 * h);
      const State k1 = rate(x, torque(interval, t0));
      const State k2 = rate(add_scaled(x, 0.5 * h, k1), tau_mid);
      const State k3 = rate(add_scaled(x, 0.5 * h, k2), tau_mid);
      const State k4 = rate(add_scaled(x, h, k3), torque(interval, t1));
      for (int j = 0; j < 4; ++j) x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    return x;
  }

  const RobotModel& model_;
  const SampledTrajectory& traj_;
  int substeps_;
};

double distance(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

double trapezoid_energy(const SampledTrajectory& traj) {
  double energy = 0.0;
  for (std::size_t i = 0; i + 1 < traj.size(); ++i) {
    const double p0 = traj.tau1[i] * traj.tau1[i] + traj.tau2[i] * traj.tau2[i];
    const double p1 = traj.tau1[i + 1] * traj.tau1[i + 1] + traj.tau2[i + 1] * traj.tau2[i + 1];
    energy += 0.5 * (p0 + p1) * (traj.t[i + 1] - traj.t[i]);
  }
  return energy;
}

// Written as !(value <= tolerance) so that a NaN from a diverged replay also fails.
bool exceeds(double value, double tolerance) { return !(value <= tolerance); }

}  // namespace

VerifyReport verify_result(const Result& result, const VerifyOptions& options) {
  check_options(options);
  check_result(result);
  const Instance& instance = result.instance;
  const SampledTrajectory& traj = result.trajectory;
  const RobotModel model(instance.robot);

  const std::optional<Vec2> q0 = model.inverse_kinematics(instance.start, instance.elbow);
  if (!q0)
    throw InputError(format("verify: start point (%.12g, %.12g) is out of the arm's reach",
                            instance.start[0], instance.start[1]));

  // Passage times within the 1e-9 slack of the ends are moved onto the sampled range.
  std::vector<double> stop_times = result.passage_times;
  for (double& tk : stop_times) tk = std::clamp(tk, traj.t.front(), traj.t.back());

  const Replay replay(model, traj, options.substeps);
  const std::vector<State> states = replay.run({(*q0)[0], (*q0)[1], 0.0, 0.0}, stop_times);

  VerifyReport report;
  report.options = options;
  for (std::size_t k = 0; k < result.order.size(); ++k) {
    const Vec2 p = model.forward_kinematics({states[k][0], states[k][1]});
    const double miss = distance(p, waypoint_with_id(instance, result.order[k]).p);
    report.waypoint_miss.push_back(miss);
    // Also taken when the miss is NaN, so a diverged replay names a waypoint.
    if (report.worst_waypoint_id < 0 || !(miss <= report.max_waypoint_miss)) {
      report.max_waypoint_miss = miss;
      report.worst_waypoint_id = result.order[k];
    }
  }
  const State& final_state = states.back();
  report.goal_miss = distance(model.forward_kinematics({final_state[0], final_state[1]}), instance.goal);
  report.final_speed = std::max(std::abs(final_state[2]), std::abs(final_state[3]));

  report.energy_reported = result.energy;
  report.energy_recomputed = trapezoid_energy(traj);
  const double energy_error = std::abs(report.energy_recomputed - report.energy_reported);
  // A zero reported energy (a motion that never needs torque) admits no relative error;
  // the absolute error is reported and judged against the same tolerance instead.
  report.energy_relative_error =
      report.energy_reported != 0.0 ? energy_error / std::abs(report.energy_reported) : energy_error;

  if (exceeds(report.max_waypoint_miss, options.waypoint_tolerance)) {
    std::size_t over = 0;
    std::size_t worst_visit = 0;
    for (std::size_t k = 0; k < report.waypoint_miss.size(); ++k) {
      if (exceeds(report.waypoint_miss[k], options.waypoint_tolerance)) ++over;
      if (result.order[k] == report.worst_waypoint_id) worst_visit = k;
    }
    report.failures.push_back(format(
        "Waypoint %d (visit %zu) is missed by %.3g m at t = %.6g s, above the tolerance %.3g m "
        "(%zu of %zu visits over tolerance).",
        report.worst_waypoint_id, worst_visit + 1, report.max_waypoint_miss,
        result.passage_times[worst_visit], options.waypoint_tolerance, over,
        report.waypoint_miss.size()));
  }
  if (exceeds(report.goal_miss, options.goal_tolerance))
    report.failures.push_back(format("The goal is missed by %.3g m at t_final, above the tolerance %.3g m.",
                                     report.goal_miss, options.goal_tolerance));
  if (exceeds(report.final_speed, options.final_speed_tolerance))
    report.failures.push_back(format("The final joint speed is %.3g rad/s, above the tolerance %.3g rad/s.",
                                     report.final_speed, options.final_speed_tolerance));
  if (exceeds(report.energy_relative_error, options.energy_relative_tolerance))
    report.failures.push_back(format(
        "The energy recomputed from the torque samples, %.9g, differs from the reported %.9g "
        "by %.3g (%s), above the tolerance %.3g.",
        report.energy_recomputed, report.energy_reported, report.energy_relative_error,
        report.energy_reported != 0.0 ? "relative" : "absolute, the reported energy being 0",
        options.energy_relative_tolerance));
  report.passed = report.failures.empty();
  return report;
}

nlohmann::json verify_report_to_json(const VerifyReport& report) {
  return {
      {"passed", report.passed},
      {"failures", report.failures},
      {"max_waypoint_miss", report.max_waypoint_miss},
      {"worst_waypoint_id", report.worst_waypoint_id},
      {"waypoint_miss", report.waypoint_miss},
      {"goal_miss", report.goal_miss},
      {"final_speed", report.final_speed},
      {"energy_reported", report.energy_reported},
      {"energy_recomputed", report.energy_recomputed},
      {"energy_relative_error", report.energy_relative_error},
      {"tolerances",
       {{"waypoint_tolerance", report.options.waypoint_tolerance},
        {"goal_tolerance", report.options.goal_tolerance},
        {"final_speed_tolerance", report.options.final_speed_tolerance},
        {"energy_relative_tolerance", report.options.energy_relative_tolerance},
        {"substeps", report.options.substeps}}},
  };
}

}  // namespace multigoal
