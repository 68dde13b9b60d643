#include "solve/verify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace multigoal {

namespace {

// (q1, q2, qd1, qd2)
using State = std::array<double, 4>;

// The automatic shooting interval under gravity [s]: a few tenths of 1 / sqrt(g / l) for
// the arms of the instances, so that a stretch's errors grow by a small factor only.
constexpr double kGravityShootingInterval = 0.25;

template <typename... Args>
std::string format(const char* pattern, Args... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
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

// Integrates the state under the torque samples. Within one sample interval the torque is
// linear in time, so RK4 sees a smooth right-hand side as long as no step crosses a sample
// time: every stretch is cut at the sample times, and each piece of a sample interval gets
// `substeps` steps. Stretches end at passage times, so the state there is integrated, not
// interpolated.
class Replay {
 public:
  // Called with the time and state at the end of every RK4 step.
  using Observer = std::function<void(double, const State&)>;

  Replay(const RobotModel& model, const SampledTrajectory& traj, int substeps, Observer observer = {})
      : model_(model), traj_(traj), substeps_(substeps), observer_(std::move(observer)) {}

  // The state at time `to` of the motion that is in state `x` at time `from`; both inside
  // the sample range, from <= to.
  State advance(State x, double from, double to) const {
    if (!(to > from)) return x;
    const std::size_t n = traj_.size();
    // The interval with t[i] <= from < t[i + 1] (the last one when from is at its end).
    std::size_t i = static_cast<std::size_t>(std::upper_bound(traj_.t.begin(), traj_.t.end(), from) - traj_.t.begin());
    i = std::clamp<std::size_t>(i, 1, n - 1) - 1;
    for (; from < to && i + 1 < n; ++i) {
      const double piece_end = std::min(traj_.t[i + 1], to);
      if (piece_end > from) x = integrate(x, i, from, piece_end);
      from = std::max(from, piece_end);
    }
    return x;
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
      if (observer_) observer_(t1, x);
    }
    return x;
  }

  const RobotModel& model_;
  const SampledTrajectory& traj_;
  int substeps_;
  Observer observer_;
};

// The replayed states one replay yields: at every passage time, and at t_final.
struct ReplayedStates {
  std::vector<State> at_visits;
  State at_final{};
  // Per-phase replay only: the result's own state at every passage time, where the next
  // phase starts.
  std::vector<State> phase_starts;
  // Per-phase replay with a shooting interval: the largest gaps where a phase restarted.
  double shooting_angle_gap = 0.0, shooting_speed_gap = 0.0;
};

// One replay from the start at rest over the whole horizon.
ReplayedStates replay_open_loop(const Replay& replay, const State& rest, double t_begin,
                                const std::vector<double>& stop_times, double t_end) {
  ReplayedStates out;
  State x = rest;
  double t = t_begin;
  for (double stop : stop_times) {
    x = replay.advance(x, t, stop);
    out.at_visits.push_back(x);
    t = stop;
  }
  out.at_final = replay.advance(x, t, t_end);
  return out;
}

// Multiple shooting: phase k starts from the result's own state at t_{k-1} (the first from
// the start at rest), so what a phase misses is that phase's doing, not drift carried in
// from the phases before.
// With `interval` > 0 a phase longer than it restarts from the result's own state every
// `interval`, and the gaps there are recorded.
ReplayedStates replay_per_phase(const Replay& replay, const SampledTrajectory& traj, const RobotModel& model,
                                const State& rest, double t_begin, const std::vector<double>& stop_times,
                                double t_end, double interval) {
  ReplayedStates out;
  State x = rest;
  double t = t_begin;
  auto advance_to = [&](double stop) {
    // Restarts strictly inside the phase, evenly spaced, none closer than interval / 2 to its end.
    if (interval > 0.0) {
      const int pieces = static_cast<int>(std::ceil((stop - t) / interval - 1e-9));
      const double step = (stop - t) / std::max(pieces, 1);
      for (int k = 1; k < pieces; ++k) {
        const double s = t + step;
        const State end = replay.advance(x, t, s);
        x = sampled_state_at(traj, model, s);
        out.shooting_angle_gap = std::max({out.shooting_angle_gap, std::abs(end[0] - x[0]), std::abs(end[1] - x[1])});
        out.shooting_speed_gap = std::max({out.shooting_speed_gap, std::abs(end[2] - x[2]), std::abs(end[3] - x[3])});
        if (std::isnan(end[0] + end[1] + end[2] + end[3])) out.shooting_angle_gap = out.shooting_speed_gap = NAN;
        t = s;
      }
    }
    return replay.advance(x, t, stop);
  };
  for (double stop : stop_times) {
    out.at_visits.push_back(advance_to(stop));
    x = sampled_state_at(traj, model, stop);
    out.phase_starts.push_back(x);
    t = stop;
  }
  out.at_final = advance_to(t_end);
  return out;
}

// What one replay says about the visits, the goal and the final speed.
struct Figures {
  std::vector<double> waypoint_miss;
  double max_waypoint_miss = 0.0;
  int worst_waypoint_id = -1;
  std::size_t worst_visit = 0;  // index into the order
  double goal_miss = 0.0;
  double final_speed = 0.0;
  // Per-phase replay only: how far the end of each phase's replay lands from the state
  // the next phase starts from (the result's own), largest over the passage times.
  double angle_defect = 0.0;  // max |q_j| difference [rad]
  double speed_defect = 0.0;  // max |qd_j| difference [rad/s]
  std::size_t angle_defect_visit = 0, speed_defect_visit = 0;  // indices into the order
};

double trapezoid_energy(const SampledTrajectory& traj) {
  double energy = 0.0;
  for (std::size_t i = 0; i + 1 < traj.size(); ++i) {
    const double p0 = traj.tau1[i] * traj.tau1[i] + traj.tau2[i] * traj.tau2[i];
    const double p1 = traj.tau1[i + 1] * traj.tau1[i + 1] + traj.tau2[i + 1] * traj.tau2[i + 1];
    energy += 0.5 * (p0 + p1) * (traj.t[i + 1] - traj.t[i]);
  }
  return energy;
}

// The trapezoidal rule on every other sample (the last interval alone when their number is
// odd): its distance to the full rule estimates the quadrature error of the samples.
double trapezoid_energy_every_other(const SampledTrajectory& traj) {
  auto power = [&traj](std::size_t i) { return traj.tau1[i] * traj.tau1[i] + traj.tau2[i] * traj.tau2[i]; };
  double energy = 0.0;
  std::size_t i = 0;
  for (; i + 2 < traj.size(); i += 2) energy += 0.5 * (power(i) + power(i + 2)) * (traj.t[i + 2] - traj.t[i]);
  if (i + 1 < traj.size()) energy += 0.5 * (power(i) + power(i + 1)) * (traj.t[i + 1] - traj.t[i]);
  return energy;
}

// What the result's solver says about its energy's accuracy, relative: the mesh
// refinement's tolerance, or the last pass's energy change when that is larger (a result
// the refinement could not bring to tolerance). Nothing without a refined mesh record.
std::optional<double> mesh_energy_accuracy(const Result& result) {
  // A uniform mesh (--uniform-mesh) carries the tolerance it was not held to.
  if (!result.solver.mesh || result.solver.mesh->outcome == MeshOutcome::Off) return std::nullopt;
  const MeshRecord& mesh = *result.solver.mesh;
  if (!std::isfinite(mesh.tolerance)) return std::nullopt;
  double accuracy = mesh.tolerance;
  if (!mesh.passes.empty() && std::isfinite(mesh.passes.back().energy_gap_relative))
    accuracy = std::max(accuracy, std::abs(mesh.passes.back().energy_gap_relative));
  return accuracy;
}

// Written as !(value <= tolerance) so that a NaN from a diverged replay also fails.
bool exceeds(double value, double tolerance) { return !(value <= tolerance); }

Figures judge(const RobotModel& model, const Result& result, const ReplayedStates& states) {
  Figures f;
  for (std::size_t k = 0; k < result.order.size(); ++k) {
    const Vec2 p = model.forward_kinematics({states.at_visits[k][0], states.at_visits[k][1]});
    const double miss = distance(p, waypoint_with_id(result.instance, result.order[k]).p);
    f.waypoint_miss.push_back(miss);
    // Also taken when the miss is NaN, so a diverged replay names a waypoint.
    if (f.worst_waypoint_id < 0 || !(miss <= f.max_waypoint_miss)) {
      f.max_waypoint_miss = miss;
      f.worst_waypoint_id = result.order[k];
      f.worst_visit = k;
    }
  }
  for (std::size_t k = 0; k < states.phase_starts.size(); ++k) {
    const State& end = states.at_visits[k];
    const State& next = states.phase_starts[k];
    const double angle = std::max(std::abs(end[0] - next[0]), std::abs(end[1] - next[1]));
    const double speed = std::max(std::abs(end[2] - next[2]), std::abs(end[3] - next[3]));
    if (k == 0 || !(angle <= f.angle_defect)) {
      f.angle_defect = angle;
      f.angle_defect_visit = k;
    }
    if (k == 0 || !(speed <= f.speed_defect)) {
      f.speed_defect = speed;
      f.speed_defect_visit = k;
    }
  }
  const State& x = states.at_final;
  f.goal_miss = distance(model.forward_kinematics({x[0], x[1]}), result.instance.goal);
  f.final_speed = std::max(std::abs(x[2]), std::abs(x[3]));
  return f;
}

enum class LimitKind { Torque, Speed, Position };

// The worst value of one kind of limit seen so far, over the joints that have that limit.
class LimitTracker {
 public:
  LimitTracker(LimitKind kind, const JointLimits& limits) : kind_(kind) {
    for (int j = 0; j < 2; ++j) {
      switch (kind) {
        case LimitKind::Torque: lower_[j] = -limits.torque[j], upper_[j] = limits.torque[j]; break;
        case LimitKind::Speed: lower_[j] = -limits.speed[j], upper_[j] = limits.speed[j]; break;
        case LimitKind::Position:
          lower_[j] = limits.position_lower[j], upper_[j] = limits.position_upper[j];
          break;
      }
      checked_[j] = std::isfinite(lower_[j]) || std::isfinite(upper_[j]);
    }
  }

  // `joint` 0-based.
  void consider(int joint, double time, LimitSource source, double value) {
    if (!checked_[joint]) return;
    const double lo = lower_[joint], hi = upper_[joint];
    // NaN (a diverged replay) stays NaN all the way, and is taken as the worst below.
    double violation = std::max({lo - value, value - hi, 0.0});
    if (std::isnan(value)) violation = value;
    double relative = violation, usage = -kNoLimit;  // -inf: no share (half-open range)
    if (kind_ == LimitKind::Position) {
      const double width = hi - lo;
      if (std::isfinite(width)) {
        if (width > 0.0) relative = violation / width;
        else if (violation > 0.0) relative = kNoLimit;
        if (width > 0.0) usage = std::abs(value - 0.5 * (lo + hi)) / (0.5 * width);
      }
    } else {
      relative = hi > 0.0 ? violation / hi : (violation > 0.0 ? kNoLimit : 0.0);
      usage = hi > 0.0 ? std::abs(value) / hi : (value != 0.0 ? kNoLimit : 0.0);
    }
    if (std::isnan(value)) relative = usage = value;
    if (usage > share_) share_ = usage;
    if (std::isnan(usage) && !std::isnan(share_)) share_ = usage;

    const bool take = !seen_ || (std::isnan(relative) && !std::isnan(worst_.relative_violation)) ||
                      relative > worst_.relative_violation ||
                      (relative == worst_.relative_violation && usage > worst_usage_);
    if (!take) return;
    seen_ = true;
    worst_usage_ = usage;
    worst_.violation = violation;
    worst_.relative_violation = relative;
    worst_.joint = joint + 1;
    worst_.time = time;
    worst_.source = source;
    worst_.value = value;
    worst_.lower = lo;
    worst_.upper = hi;
  }

  LimitCheck result(double tolerance) const {
    LimitCheck out = worst_;
    out.share_used = std::isinf(share_) && share_ < 0 ? 0.0 : share_;
    out.passed = !exceeds(out.relative_violation, tolerance);
    return out;
  }

 private:
  LimitKind kind_;
  Vec2 lower_{}, upper_{};
  bool checked_[2] = {false, false};
  bool seen_ = false;
  double worst_usage_ = -kNoLimit;
  double share_ = -kNoLimit;
  LimitCheck worst_;
};

// The trackers of the kinds of limit the robot has, fed by the samples and the replay.
struct LimitTrackers {
  std::optional<LimitTracker> torque, speed, position;

  explicit LimitTrackers(const JointLimits& limits) {
    if (limits.has_torque()) torque.emplace(LimitKind::Torque, limits);
    if (limits.has_speed()) speed.emplace(LimitKind::Speed, limits);
    if (limits.has_position()) position.emplace(LimitKind::Position, limits);
  }

  void sample(const SampledTrajectory& traj, std::size_t i) {
    const double t = traj.t[i];
    const double tau[2] = {traj.tau1[i], traj.tau2[i]}, qd[2] = {traj.dq1[i], traj.dq2[i]},
                 q[2] = {traj.q1[i], traj.q2[i]};
    for (int j = 0; j < 2; ++j) {
      if (torque) torque->consider(j, t, LimitSource::Samples, tau[j]);
      if (speed) speed->consider(j, t, LimitSource::Samples, qd[j]);
      if (position) position->consider(j, t, LimitSource::Samples, q[j]);
    }
  }

  // The replay has no torque of its own: between two samples it interpolates them
  // linearly, so its |tau| never exceeds theirs.
  void replayed(double t, const State& x) {
    for (int j = 0; j < 2; ++j) {
      if (speed) speed->consider(j, t, LimitSource::Replay, x[2 + j]);
      if (position) position->consider(j, t, LimitSource::Replay, x[j]);
    }
  }
};

const char* limit_unit(LimitKind kind) {
  switch (kind) {
    case LimitKind::Torque: return "N m";
    case LimitKind::Speed: return "rad/s";
    case LimitKind::Position: return "rad";
  }
  return "";
}

std::string limit_failure(LimitKind kind, const LimitCheck& c, double tolerance) {
  const char* unit = limit_unit(kind);
  const char* source = c.source == LimitSource::Samples ? "on the samples" : "in the per-phase replay";
  if (kind == LimitKind::Position)
    return format(
        "The position limit is violated: joint %d is at %.6g rad at t = %.6g s (%s), %.3g rad outside its range "
        "[%.6g, %.6g] rad (%.3g of the range width), above the tolerance %.3g.",
        c.joint, c.value, c.time, source, c.violation, c.lower, c.upper, c.relative_violation, tolerance);
  return format(
      "The %s limit is exceeded: joint %d reaches %.6g %s at t = %.6g s (%s), %.3g %s over its limit %.6g %s "
      "(%.3g of the limit), above the tolerance %.3g.",
      kind == LimitKind::Torque ? "torque" : "speed", c.joint, c.value, unit, c.time, source, c.violation, unit,
      c.upper, unit, c.relative_violation, tolerance);
}

nlohmann::json limit_json(LimitKind kind, const LimitCheck& c) {
  nlohmann::json j = {
      {"passed", c.passed},
      {"violation", c.violation},
      {"relative_violation", c.relative_violation},
      {"joint", c.joint},
      {"time", c.time},
      {"source", to_string(c.source)},
      {"value", c.value},
      {"share_used", c.share_used},
  };
  if (kind == LimitKind::Position) {
    j["lower"] = c.lower;
    j["upper"] = c.upper;
  } else {
    j["limit"] = c.upper;
  }
  return j;
}

}  // namespace

const char* to_string(LimitSource source) { return source == LimitSource::Samples ? "samples" : "replay"; }

const char* to_string(ReplayMode mode) {
  switch (mode) {
    case ReplayMode::PerPhase: return "per-phase";
    case ReplayMode::OpenLoop: return "open-loop";
  }
  return "?";
}

const OptionTable<VerifyOptions>& verify_option_table() {
  using namespace option_range;
  using O = VerifyOptions;
  using R = ReplayMode;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("waypoint_tolerance", "--waypoint-tol", &O::waypoint_tolerance, at_least(0), "Largest waypoint miss [m]")
          .number("goal_tolerance", "--goal-tol", &O::goal_tolerance, at_least(0), "Largest goal miss [m]")
          .number("final_speed_tolerance", "--speed-tol", &O::final_speed_tolerance, at_least(0),
                  "Largest final joint speed [rad/s]")
          .number("energy_relative_tolerance", "--energy-tol", &O::energy_relative_tolerance, at_least(0),
                  "Largest relative energy error (0: automatic, from the result's mesh accuracy and the "
                  "samples' quadrature error)")
          .number("junction_angle_tolerance", "--junction-angle-tol", &O::junction_angle_tolerance, at_least(0),
                  "Per-phase replay: largest joint-angle gap where two phases join [rad]")
          .number("junction_speed_tolerance", "--junction-speed-tol", &O::junction_speed_tolerance, at_least(0),
                  "Per-phase replay: largest joint-speed gap where two phases join [rad/s]")
          .number("limit_relative_tolerance", "--limit-tol", &O::limit_relative_tolerance, at_least(0),
                  "Largest violation of a torque, speed or position limit of the robot, relative to the limit "
                  "(position: to the range width)")
          .number("substeps", "--substeps", &O::substeps, closed(1, 10000), "RK4 steps per sample interval")
          .number("shooting_interval", "--shooting-interval", &O::shooting_interval, at_least(0),
                  "Per-phase replay: longest stretch replayed from one state [s] (0: 0.25 s under gravity, whole "
                  "phases otherwise)")
          .choice("replay", "--replay", &O::replay,
                  {{to_string(R::PerPhase), R::PerPhase}, {to_string(R::OpenLoop), R::OpenLoop}},
                  "The judged replay: per-phase (each phase from the result's own state at its start) or "
                  "open-loop (the whole horizon from the start at rest; always reported)");
  return table;
}

void VerifyOptions::validate() const { verify_option_table().validate(*this); }
nlohmann::json VerifyOptions::to_json() const { return verify_option_table().to_json(*this); }

ReplayMode replay_mode_from_string(const std::string& name) {
  if (name == "per-phase") return ReplayMode::PerPhase;
  if (name == "open-loop") return ReplayMode::OpenLoop;
  throw InputError("the replay must be 'per-phase' or 'open-loop', got '" + name + "'");
}

std::array<double, 4> sampled_state_at(const SampledTrajectory& traj, const RobotModel& model, double t) {
  const std::size_t n = traj.size();
  if (n < 2) throw InputError("verify: interpolating a state needs at least 2 samples");
  t = std::clamp(t, traj.t.front(), traj.t.back());
  std::size_t i = static_cast<std::size_t>(std::upper_bound(traj.t.begin(), traj.t.end(), t) - traj.t.begin());
  i = std::clamp<std::size_t>(i, 1, n - 1) - 1;  // t[i] <= t <= t[i + 1]
  const double h = traj.t[i + 1] - traj.t[i];
  const double s = (t - traj.t[i]) / h;
  // Cubic Hermite basis on [0, 1]: values at both ends (h00, h01) and slopes (h10, h11).
  const double h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
  const double h10 = s * (1.0 - s) * (1.0 - s);
  const double h01 = s * s * (3.0 - 2.0 * s);
  const double h11 = s * s * (s - 1.0);
  // The samples carry no acceleration; the torque sample gives it through the model, so
  // the slope of dq comes from the same dynamics the replay integrates. Where the torque
  // jumps (at a passage time between two samples) the two ends' accelerations belong to
  // different phases and dq has a kink; the error is then O(dt * jump), no worse than the
  // replay's own linear torque interpolation across that interval.
  const Vec2 a0 = model.forward_dynamics({traj.q1[i], traj.q2[i]}, {traj.dq1[i], traj.dq2[i]},
                                         {traj.tau1[i], traj.tau2[i]});
  const Vec2 a1 = model.forward_dynamics({traj.q1[i + 1], traj.q2[i + 1]}, {traj.dq1[i + 1], traj.dq2[i + 1]},
                                         {traj.tau1[i + 1], traj.tau2[i + 1]});
  const auto hermite = [&](double v0, double slope0, double v1, double slope1) {
    return h00 * v0 + h * h10 * slope0 + h01 * v1 + h * h11 * slope1;
  };
  return {hermite(traj.q1[i], traj.dq1[i], traj.q1[i + 1], traj.dq1[i + 1]),
          hermite(traj.q2[i], traj.dq2[i], traj.q2[i + 1], traj.dq2[i + 1]),
          hermite(traj.dq1[i], a0[0], traj.dq1[i + 1], a1[0]),
          hermite(traj.dq2[i], a0[1], traj.dq2[i + 1], a1[1])};
}

VerifyReport verify_result(const Result& result, const VerifyOptions& options) {
  options.validate();
  check_result(result);
  const Instance& instance = result.instance;
  const SampledTrajectory& traj = result.trajectory;
  const RobotModel model(instance.robot);

  const std::optional<Vec2> q0 = model.inverse_kinematics(instance.start, instance.elbow);
  if (!q0)
    throw InputError(format("verify: start point (%.12g, %.12g) is out of the arm's reach",
                            instance.start[0], instance.start[1]));
  // The inverse kinematics gives q1 in (-pi, pi]; a result may start a whole turn away
  // from it (its position limits can ask for that). The same arm pose, so each angle is
  // taken the whole turns nearest the first sample: the replay's angles then compare with
  // the result's (junctions, position limits).
  const auto nearest_turn = [](double angle, double near) {
    return angle + 2.0 * M_PI * std::round((near - angle) / (2.0 * M_PI));
  };
  const State rest{nearest_turn((*q0)[0], traj.q1.front()), nearest_turn((*q0)[1], traj.q2.front()), 0.0, 0.0};

  // Passage times within the 1e-9 slack of the ends are moved onto the sampled range.
  std::vector<double> stop_times = result.passage_times;
  for (double& tk : stop_times) tk = std::clamp(tk, traj.t.front(), traj.t.back());

  // The open-loop replay runs in either mode (it costs about as much as the per-phase one,
  // a few 1e5 model evaluations): judged or not, its drift is worth reading.
  const Replay replay(model, traj, options.substeps);
  const Figures open_loop =
      judge(model, result, replay_open_loop(replay, rest, traj.t.front(), stop_times, traj.t.back()));
  // The limits are checked on the samples and along the per-phase replay, in either mode:
  // the open-loop replay drifts off the result's motion, so its states say little about
  // where the result's motion goes.
  LimitTrackers limits(instance.robot.limits);
  for (std::size_t i = 0; i < traj.size(); ++i) limits.sample(traj, i);
  const Replay observed(model, traj, options.substeps,
                        [&limits](double t, const State& x) { limits.replayed(t, x); });
  const double shooting_interval = options.shooting_interval > 0.0  ? options.shooting_interval
                                   : instance.robot.gravity != 0.0 ? kGravityShootingInterval
                                                                   : 0.0;
  const ReplayedStates per_phase_states =
      replay_per_phase(observed, traj, model, rest, traj.t.front(), stop_times, traj.t.back(), shooting_interval);
  const Figures per_phase = judge(model, result, per_phase_states);
  const Figures& judged = options.replay == ReplayMode::PerPhase ? per_phase : open_loop;

  VerifyReport report;
  report.options = options;
  report.replay = options.replay;
  const bool any_visit = !result.order.empty();
  report.max_waypoint_miss = judged.max_waypoint_miss;
  report.worst_waypoint_id = judged.worst_waypoint_id;
  report.worst_waypoint_visit = any_visit ? static_cast<int>(judged.worst_visit) + 1 : 0;
  report.worst_waypoint_time = any_visit ? result.passage_times[judged.worst_visit] : 0.0;
  report.waypoint_miss = judged.waypoint_miss;
  report.goal_miss = judged.goal_miss;
  report.final_speed = judged.final_speed;
  if (options.replay == ReplayMode::PerPhase && any_visit) {
    report.junction_angle_defect = judged.angle_defect;
    report.junction_angle_defect_visit = static_cast<int>(judged.angle_defect_visit) + 1;
    report.junction_speed_defect = judged.speed_defect;
    report.junction_speed_defect_visit = static_cast<int>(judged.speed_defect_visit) + 1;
  }
  report.shooting_interval = shooting_interval;
  report.shooting_angle_defect = per_phase_states.shooting_angle_gap;
  report.shooting_speed_defect = per_phase_states.shooting_speed_gap;
  report.open_loop_max_waypoint_miss = open_loop.max_waypoint_miss;
  report.open_loop_worst_waypoint_id = open_loop.worst_waypoint_id;
  report.open_loop_worst_waypoint_visit = any_visit ? static_cast<int>(open_loop.worst_visit) + 1 : 0;
  report.open_loop_worst_waypoint_time = any_visit ? result.passage_times[open_loop.worst_visit] : 0.0;
  report.open_loop_waypoint_miss = open_loop.waypoint_miss;
  report.open_loop_goal_miss = open_loop.goal_miss;
  report.open_loop_final_speed = open_loop.final_speed;

  for (std::size_t i = 0; i < traj.size(); ++i) {
    report.peak_torque[0] = std::max(report.peak_torque[0], std::abs(traj.tau1[i]));
    report.peak_torque[1] = std::max(report.peak_torque[1], std::abs(traj.tau2[i]));
    report.peak_speed[0] = std::max(report.peak_speed[0], std::abs(traj.dq1[i]));
    report.peak_speed[1] = std::max(report.peak_speed[1], std::abs(traj.dq2[i]));
  }
  const double limit_tol = options.limit_relative_tolerance;
  if (limits.torque) report.torque_limit = limits.torque->result(limit_tol);
  if (limits.speed) report.speed_limit = limits.speed->result(limit_tol);
  if (limits.position) report.position_limit = limits.position->result(limit_tol);

  report.energy_reported = result.energy;
  report.energy_recomputed = trapezoid_energy(traj);
  const double energy_error = std::abs(report.energy_recomputed - report.energy_reported);
  // A zero reported energy (a motion that never needs torque) admits no relative error;
  // the absolute error is reported and judged against the same tolerance instead.
  report.energy_relative_error =
      report.energy_reported != 0.0 ? energy_error / std::abs(report.energy_reported) : energy_error;
  if (options.energy_relative_tolerance > 0.0) {
    report.energy_tolerance = options.energy_relative_tolerance;
    report.energy_tolerance_source = "given";
  } else if (const std::optional<double> mesh = mesh_energy_accuracy(result)) {
    // Twice each part: the mesh's figure is an estimate (the change between two passes),
    // and so is the quadrature's; what an edit of a tenth of a percent must not pass.
    const double scale = std::max(std::abs(report.energy_recomputed), 1e-300);
    report.energy_mesh_part = 2.0 * *mesh;
    report.energy_quadrature_part =
        2.0 * std::abs(report.energy_recomputed - trapezoid_energy_every_other(traj)) / scale;
    report.energy_tolerance = report.energy_mesh_part + report.energy_quadrature_part;
    report.energy_tolerance_source = "automatic";
  } else {
    report.energy_tolerance = 1e-2;
    report.energy_tolerance_source = "automatic, no refined mesh (a uniform mesh has no accuracy check)";
  }

  // Says which replay a judged figure comes from, so a failure reads right in either mode.
  const char* replay_words = options.replay == ReplayMode::PerPhase
                                 ? "per-phase replay, from the result's state at the phase start"
                                 : "open-loop replay, from the start at rest";
  if (exceeds(report.max_waypoint_miss, options.waypoint_tolerance)) {
    std::size_t over = 0;
    for (double miss : report.waypoint_miss)
      if (exceeds(miss, options.waypoint_tolerance)) ++over;
    report.failures.push_back(format(
        "Waypoint %d (visit %d) is missed by %.3g m at t = %.6g s (%s), above the tolerance %.3g m "
        "(%zu of %zu visits over tolerance).",
        report.worst_waypoint_id, report.worst_waypoint_visit, report.max_waypoint_miss,
        report.worst_waypoint_time, replay_words, options.waypoint_tolerance, over, report.waypoint_miss.size()));
  }
  if (exceeds(report.goal_miss, options.goal_tolerance))
    report.failures.push_back(format("The goal is missed by %.3g m at t_final (%s), above the tolerance %.3g m.",
                                     report.goal_miss, replay_words, options.goal_tolerance));
  if (exceeds(report.final_speed, options.final_speed_tolerance))
    report.failures.push_back(format("The final joint speed is %.3g rad/s (%s), above the tolerance %.3g rad/s.",
                                     report.final_speed, replay_words, options.final_speed_tolerance));
  // Small per-phase misses alone do not make one motion: a result whose state jumps at a
  // waypoint would pass them, so the gaps where the phases join are judged as well.
  if (exceeds(report.junction_angle_defect, options.junction_angle_tolerance)) {
    const std::size_t k = static_cast<std::size_t>(report.junction_angle_defect_visit - 1);
    report.failures.push_back(format(
        "At waypoint %d (visit %d, t = %.6g s) the replay of the phase ending there is %.3g rad from the "
        "result's own joint angles, where the next phase starts, above the tolerance %.3g rad.",
        result.order[k], report.junction_angle_defect_visit, result.passage_times[k],
        report.junction_angle_defect, options.junction_angle_tolerance));
  }
  if (exceeds(report.junction_speed_defect, options.junction_speed_tolerance)) {
    const std::size_t k = static_cast<std::size_t>(report.junction_speed_defect_visit - 1);
    report.failures.push_back(format(
        "At waypoint %d (visit %d, t = %.6g s) the replay of the phase ending there is %.3g rad/s from the "
        "result's own joint speeds, where the next phase starts, above the tolerance %.3g rad/s.",
        result.order[k], report.junction_speed_defect_visit, result.passage_times[k],
        report.junction_speed_defect, options.junction_speed_tolerance));
  }
  if (exceeds(report.shooting_angle_defect, options.junction_angle_tolerance))
    report.failures.push_back(format("Inside a phase, where the replay restarts every %.3g s, it is %.3g rad from "
                                     "the result's own joint angles, above the tolerance %.3g rad.",
                                     report.shooting_interval, report.shooting_angle_defect,
                                     options.junction_angle_tolerance));
  if (exceeds(report.shooting_speed_defect, options.junction_speed_tolerance))
    report.failures.push_back(format("Inside a phase, where the replay restarts every %.3g s, it is %.3g rad/s "
                                     "from the result's own joint speeds, above the tolerance %.3g rad/s.",
                                     report.shooting_interval, report.shooting_speed_defect,
                                     options.junction_speed_tolerance));
  if (exceeds(report.energy_relative_error, report.energy_tolerance))
    report.failures.push_back(format(
        "The energy recomputed from the torque samples, %.9g, differs from the reported %.9g "
        "by %.3g (%s), above the tolerance %.3g (%s).",
        report.energy_recomputed, report.energy_reported, report.energy_relative_error,
        report.energy_reported != 0.0 ? "relative" : "absolute, the reported energy being 0",
        report.energy_tolerance, report.energy_tolerance_source.c_str()));
  const std::pair<LimitKind, const std::optional<LimitCheck>*> limit_checks[] = {
      {LimitKind::Torque, &report.torque_limit},
      {LimitKind::Speed, &report.speed_limit},
      {LimitKind::Position, &report.position_limit}};
  for (const auto& [kind, check] : limit_checks)
    if (*check && !(*check)->passed) report.failures.push_back(limit_failure(kind, **check, limit_tol));
  report.passed = report.failures.empty();
  return report;
}

nlohmann::json verify_report_to_json(const VerifyReport& report) {
  nlohmann::json limits = nlohmann::json::object();
  if (report.torque_limit) limits["torque"] = limit_json(LimitKind::Torque, *report.torque_limit);
  if (report.speed_limit) limits["speed"] = limit_json(LimitKind::Speed, *report.speed_limit);
  if (report.position_limit) limits["position"] = limit_json(LimitKind::Position, *report.position_limit);
  return {
      {"passed", report.passed},
      {"failures", report.failures},
      {"replay", to_string(report.replay)},
      {"max_waypoint_miss", report.max_waypoint_miss},
      {"worst_waypoint_id", report.worst_waypoint_id},
      {"worst_waypoint_visit", report.worst_waypoint_visit},
      {"worst_waypoint_time", report.worst_waypoint_time},
      {"waypoint_miss", report.waypoint_miss},
      {"goal_miss", report.goal_miss},
      {"final_speed", report.final_speed},
      {"junction_angle_defect", report.junction_angle_defect},
      {"junction_angle_defect_visit", report.junction_angle_defect_visit},
      {"junction_speed_defect", report.junction_speed_defect},
      {"junction_speed_defect_visit", report.junction_speed_defect_visit},
      {"shooting_interval", report.shooting_interval},
      {"shooting_angle_defect", report.shooting_angle_defect},
      {"shooting_speed_defect", report.shooting_speed_defect},
      {"open_loop_max_waypoint_miss", report.open_loop_max_waypoint_miss},
      {"open_loop_worst_waypoint_id", report.open_loop_worst_waypoint_id},
      {"open_loop_worst_waypoint_visit", report.open_loop_worst_waypoint_visit},
      {"open_loop_worst_waypoint_time", report.open_loop_worst_waypoint_time},
      {"open_loop_waypoint_miss", report.open_loop_waypoint_miss},
      {"open_loop_goal_miss", report.open_loop_goal_miss},
      {"open_loop_final_speed", report.open_loop_final_speed},
      {"energy_reported", report.energy_reported},
      {"energy_recomputed", report.energy_recomputed},
      {"energy_relative_error", report.energy_relative_error},
      {"energy_tolerance",
       {{"value", report.energy_tolerance},
        {"source", report.energy_tolerance_source},
        {"mesh_part", report.energy_mesh_part},
        {"quadrature_part", report.energy_quadrature_part}}},
      {"peak_torque", report.peak_torque},
      {"peak_speed", report.peak_speed},
      {"limits", limits},
      {"tolerances",
       {{"waypoint_tolerance", report.options.waypoint_tolerance},
        {"goal_tolerance", report.options.goal_tolerance},
        {"final_speed_tolerance", report.options.final_speed_tolerance},
        {"energy_relative_tolerance", report.options.energy_relative_tolerance},
        {"junction_angle_tolerance", report.options.junction_angle_tolerance},
        {"junction_speed_tolerance", report.options.junction_speed_tolerance},
        {"limit_relative_tolerance", report.options.limit_relative_tolerance},
        {"substeps", report.options.substeps}}},
  };
}

}  // namespace multigoal
