#pragma once
// An independent check of a result: the reported torque samples are replayed through the
// forward dynamics with a classical Runge-Kutta integrator from the start state. Shares
// nothing with the collocation code (only the robot model and the result reader).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "result.hpp"

namespace multigoal {

struct VerifyOptions {
  double waypoint_tolerance = 1e-3;       // [m], largest miss at the passage times
  double goal_tolerance = 1e-3;           // [m], end-effector miss at t_final
  double final_speed_tolerance = 1e-2;    // [rad/s], largest |qd| at t_final
  double energy_relative_tolerance = 1e-2;  // |E_replayed - E_reported| / E_reported
  int substeps = 4;                       // RK4 steps per torque sample interval
};

struct VerifyReport {
  double max_waypoint_miss = 0.0;   // [m]
  int worst_waypoint_id = -1;
  std::vector<double> waypoint_miss;  // per visit, in visit order [m]
  double goal_miss = 0.0;           // [m]
  double final_speed = 0.0;         // max(|qd1|, |qd2|) at t_final [rad/s]
  double energy_reported = 0.0;
  double energy_recomputed = 0.0;   // trapezoidal integral of the torque samples
  double energy_relative_error = 0.0;
  bool passed = false;
  std::vector<std::string> failures;  // one sentence per tolerance exceeded
  VerifyOptions options;            // the tolerances this report was judged against
};

// Throws InputError when the result has no trajectory or an inconsistent one.
VerifyReport verify_result(const Result& result, const VerifyOptions& options);
nlohmann::json verify_report_to_json(const VerifyReport& report);

}  // namespace multigoal
