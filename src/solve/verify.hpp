#pragma once
// An independent check of a result: the reported torque samples are replayed through the
// forward dynamics with a classical Runge-Kutta integrator. Shares nothing with the
// collocation code (only the robot model and the result reader).
//
// Two replays are run. The judged one (by default) is per phase, as in multiple shooting:
// phase k runs from passage time t_{k-1} to t_k, the first from the start at rest, every
// other from the result's own state at t_{k-1}. The open-loop replay runs the whole
// horizon from the start at rest; a free arm carries every small error (torque
// interpolation, integration) on and lets it grow, so on long horizons it drifts far from
// a trajectory each phase reproduces well (100 random waypoints, t_final 33.5 s, 4001
// samples: 1.9 cm open loop, 0.16 mm per phase). It is reported as information.
//
// Both replays use the full dynamics of the result's robot (RobotModel: gravity and joint
// friction included). Every limit of that robot (torque, speed, position) is checked on
// the samples and, for speed and position, on the states of the per-phase replay at
// every RK4 step, so a limit left between two samples is seen too.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "model/robot_model.hpp"
#include "solve/result.hpp"

namespace multigoal {

enum class ReplayMode {
  PerPhase,  // each phase from the result's own state at its start (default)
  OpenLoop,  // one replay from the start at rest over the whole horizon
};

const char* to_string(ReplayMode mode);  // "per-phase", "open-loop"
// Throws InputError for anything but the two names above.
ReplayMode replay_mode_from_string(const std::string& name);

struct VerifyOptions {
  double waypoint_tolerance = 1e-3;       // [m], largest miss at the passage times
  double goal_tolerance = 1e-3;           // [m], end-effector miss at t_final
  double final_speed_tolerance = 1e-2;    // [rad/s], largest |qd| at t_final
  // |E_samples - E_reported| / E_reported. 0 = automatic: twice what the result's own
  // accuracy allows (its mesh refinement's energy tolerance, or the last pass's energy
  // change when larger) plus twice the quadrature error of the samples (trapezoid at the
  // sample spacing against every other sample); 1e-2 for a result without a refined mesh
  // (no mesh record, or --uniform-mesh).
  double energy_relative_tolerance = 0.0;
  // Per-phase replay only: the largest gap, at a passage time, between the end of that
  // phase's replay and the result's own state the next phase starts from.
  double junction_angle_tolerance = 1e-3;  // [rad], max_j |q_j gap|
  double junction_speed_tolerance = 1e-2;  // [rad/s], max_j |qd_j gap|
  // Largest violation of a limit of the robot, relative to it: (|tau_j| - limit) / limit,
  // the same for speeds, and for positions the distance outside [lower, upper] over the
  // range width (over 1 rad when the range is half-open).
  double limit_relative_tolerance = 1e-3;
  int substeps = 4;                       // RK4 steps per torque sample interval
  // Per-phase replay: the longest stretch replayed from one state [s]; a longer phase is
  // restarted from the result's own state at that spacing, and the gaps there are judged
  // by the junction tolerances. Under gravity the arm is unstable about almost every pose
  // (errors grow like exp(t sqrt(g / l))), so a replay of a long phase says nothing about
  // the result; without gravity phases are replayed whole. 0 = automatic: 0.25 s under
  // gravity, whole phases otherwise.
  double shooting_interval = 0.0;
  // The replay the waypoint, goal and final-speed tolerances judge.
  ReplayMode replay = ReplayMode::PerPhase;

  void validate() const;  // throws InputError naming the option
  nlohmann::json to_json() const;
};
const OptionTable<VerifyOptions>& verify_option_table();

// Where a limit figure comes from: a sample of the result, or a state of the per-phase
// replay (at the end of an RK4 step).
enum class LimitSource { Samples, Replay };
const char* to_string(LimitSource source);  // "samples", "replay"

// The worst of one kind of limit (torque, speed or position) over the samples and the
// per-phase replay. Joints without that limit are not checked.
struct LimitCheck {
  // The largest violation: by how much |tau_j| or |qd_j| exceeds its limit, or q_j lies
  // outside [lower, upper]; 0 when within [N m, rad/s, rad].
  double violation = 0.0;
  // The same relative to the limit (position: to the range width hi - lo, or per 1 rad
  // when the range is half-open). The figure judged against limit_relative_tolerance.
  double relative_violation = 0.0;
  // Where the worst violation is or, when every value is within, where the limit is the
  // most used: joint (1 or 2; 0 when nothing was checked), time [s], source, and the
  // signed value there (tau_j, qd_j or q_j).
  int joint = 0;
  double time = 0.0;
  LimitSource source = LimitSource::Samples;
  double value = 0.0;
  // That joint's bounds: [-limit, limit] for torque and speed, [lower, upper] for position.
  double lower = 0.0, upper = 0.0;
  // The share of the limit used, the largest over the checked joints, samples and replay:
  // peak |value_j| / limit_j for torque and speed; for position the peak |q_j - centre_j|
  // over the half range width (joints with a closed range only; 1 at a bound, 0 when
  // none has one). Above 1 when the limit is exceeded.
  double share_used = 0.0;
  bool passed = true;  // relative_violation within limit_relative_tolerance
};

struct VerifyReport {
  ReplayMode replay = ReplayMode::PerPhase;  // the replay the figures below come from
  double max_waypoint_miss = 0.0;   // [m]
  int worst_waypoint_id = -1;       // -1 when there are no waypoints
  int worst_waypoint_visit = 0;     // 1-based position of that waypoint in the order; 0: none
  double worst_waypoint_time = 0.0;  // its passage time [s]
  std::vector<double> waypoint_miss;  // per visit, in visit order [m]
  double goal_miss = 0.0;           // [m]
  double final_speed = 0.0;         // max(|qd1|, |qd2|) at t_final [rad/s]

  // Per-phase replay only (0 in open-loop mode): at each passage time, the gap between the
  // end of that phase's replay and the result's own state the next phase starts from.
  // Small misses say each phase's torques take the arm where the result says it goes;
  // small gaps say the phases join into one motion (without them a result whose state
  // jumps at a waypoint would pass).
  double junction_angle_defect = 0.0;   // largest max_j |q_j gap| [rad]
  int junction_angle_defect_visit = 0;  // 1-based visit at whose passage time; 0: none
  double junction_speed_defect = 0.0;   // largest max_j |qd_j gap| [rad/s]
  int junction_speed_defect_visit = 0;
  // The same gaps where a long phase was restarted inside (shooting_interval); 0 when none.
  double shooting_angle_defect = 0.0;   // [rad]
  double shooting_speed_defect = 0.0;   // [rad/s]
  double shooting_interval = 0.0;       // the spacing used [s]; 0: whole phases

  // The open-loop replay's figures, whatever `replay` is; not judged in per-phase mode.
  double open_loop_max_waypoint_miss = 0.0;
  int open_loop_worst_waypoint_id = -1;
  int open_loop_worst_waypoint_visit = 0;
  double open_loop_worst_waypoint_time = 0.0;
  std::vector<double> open_loop_waypoint_miss;
  double open_loop_goal_miss = 0.0;
  double open_loop_final_speed = 0.0;

  // Over the samples, per joint: max_i |tau_j(t_i)| [N m] and max_i |qd_j(t_i)| [rad/s].
  Vec2 peak_torque{0.0, 0.0};
  Vec2 peak_speed{0.0, 0.0};
  // One per kind of limit the robot has (none when it has no limit of that kind).
  std::optional<LimitCheck> torque_limit, speed_limit, position_limit;

  double energy_reported = 0.0;
  double energy_recomputed = 0.0;   // trapezoidal integral of the torque samples
  double energy_relative_error = 0.0;
  // The tolerance the energy was judged by, and how it was set: "given" (the option),
  // or "automatic" with its two parts, the mesh's and the samples' quadrature.
  double energy_tolerance = 0.0;
  std::string energy_tolerance_source;
  double energy_mesh_part = 0.0, energy_quadrature_part = 0.0;
  bool passed = false;
  std::vector<std::string> failures;  // one sentence per tolerance exceeded
  VerifyOptions options;            // the tolerances this report was judged against
};

// Throws InputError when the result has no trajectory or an inconsistent one.
VerifyReport verify_result(const Result& result, const VerifyOptions& options);
nlohmann::json verify_report_to_json(const VerifyReport& report);

// The result's own state (q1, q2, qd1, qd2) at time t (clamped to the sample range), where
// a per-phase replay starts. Cubic Hermite between the two neighbouring samples: dq is the
// slope of q, and the acceleration from the forward dynamics of each sample's (q, dq, tau)
// is the slope of dq. On a smooth motion that errs by O(dt^4), where linear interpolation
// errs by O(dt^2) (dt^2/8 times the curvature).
// Expects a trajectory verify_result would accept (at least 2 samples, t increasing).
std::array<double, 4> sampled_state_at(const SampledTrajectory& traj, const RobotModel& model, double t);

}  // namespace multigoal
