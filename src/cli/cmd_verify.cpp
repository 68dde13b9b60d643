#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "base/number_format.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "solve/verify.hpp"

namespace multigoal::cli {

namespace {
struct VerifyArgs {
  std::string result_path;
  VerifyOptions options;
  bool json = false;
};

// "waypoint 12 (visit 3, t = 1.234 s)", or "none" when the order is empty.
std::string worst_visit(int id, int visit, double t) {
  if (id < 0) return "none";
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "waypoint %d (visit %d, t = %.4f s)", id, visit, t);
  return buffer;
}

// One line of the summary per kind of limit the robot has: the value at the worst point
// (or where the limit is most used) against that joint's limit, the share of the limit
// used, the violation and the verdict.
void print_limit(const char* label, const char* unit, const LimitCheck& c, bool position, bool share_defined,
                 double tolerance) {
  char bounds[96];
  if (position)
    std::snprintf(bounds, sizeof bounds, "q%d %.6g rad vs [%.6g, %.6g] rad", c.joint, c.value, c.lower, c.upper);
  else
    std::snprintf(bounds, sizeof bounds, "|%s%d| %.6g vs limit %.6g %s", label[0] == 't' ? "tau" : "qd", c.joint,
                  std::abs(c.value), c.upper, unit);
  char share[96];
  if (!share_defined)
    std::snprintf(share, sizeof share, "no closed range");
  else
    std::snprintf(share, sizeof share, "%.1f%% of the %s used", 100.0 * c.share_used,
                  position ? "half range (from its centre)" : "limit");
  std::printf("%-18s%s at t = %.4f s (%s), %s; violation %.3e %s = %.3e of the %s (tolerance %.1e): %s\n",
              (std::string(label) + ":").c_str(), bounds, c.time, to_string(c.source), share, c.violation, unit,
              c.relative_violation, position ? "range width" : "limit", tolerance, c.passed ? "pass" : "FAIL");
}
}  // namespace

Action register_verify(CLI::App& root) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = root.add_subcommand(
      "verify", "Replay a result's torques through the forward dynamics (RK4) and check it independently");
  cmd->add_option("result", args->result_path, "Result JSON file")->required();
  add_option_flags(cmd, verify_option_table(), args->options);
  cmd->add_flag("--json", args->json, "Print the report as JSON");

  return [args]() {
    // Options before the file, so a bad option is named even when the file is bad too.
    args->options.validate();
    const Result r = load_result(args->result_path);
    const VerifyReport rep = verify_result(r, args->options);
    if (args->json) {
      std::cout << verify_report_to_json(rep).dump(2) << '\n';
    } else {
      const bool per_phase = rep.replay == ReplayMode::PerPhase;
      std::printf("result:           %s (%s, %s)\n", args->result_path.c_str(), r.method.c_str(), to_string(r.status));
      std::printf("replay:           %s\n", per_phase ? "per-phase (each phase from the result's own state at its "
                                                        "start, cubic Hermite between samples)"
                                                      : "open-loop (the whole horizon from the start at rest)");
      std::printf("waypoint miss:    %.3e m (worst: %s; tolerance %.1e)\n", rep.max_waypoint_miss,
                  worst_visit(rep.worst_waypoint_id, rep.worst_waypoint_visit, rep.worst_waypoint_time).c_str(),
                  args->options.waypoint_tolerance);
      std::printf("goal miss:        %.3e m (tolerance %.1e)\n", rep.goal_miss, args->options.goal_tolerance);
      std::printf("final speed:      %.3e rad/s (tolerance %.1e)\n", rep.final_speed,
                  args->options.final_speed_tolerance);
      if (per_phase)
        std::printf("phase junctions:  %.3e rad, %.3e rad/s (tolerances %.1e, %.1e)\n", rep.junction_angle_defect,
                    rep.junction_speed_defect, args->options.junction_angle_tolerance,
                    args->options.junction_speed_tolerance);
      if (rep.shooting_interval > 0)
        std::printf("restarts:         every %.3g s inside phases (gravity): gaps %.3e rad, %.3e rad/s\n",
                    rep.shooting_interval, rep.shooting_angle_defect, rep.shooting_speed_defect);
      std::printf("energy:           reported %.6f, from torque samples %.6f (relative error %.2e; tolerance %.1e, %s)\n",
                  rep.energy_reported, rep.energy_recomputed, rep.energy_relative_error, rep.energy_tolerance,
                  rep.energy_tolerance_source == "automatic"
                      ? ("automatic: mesh " + format_number(rep.energy_mesh_part, 2) + " + quadrature " +
                         format_number(rep.energy_quadrature_part, 2))
                            .c_str()
                      : rep.energy_tolerance_source.c_str());
      if (per_phase)
        std::printf("open loop:        waypoint miss %.3e m (worst: %s), goal miss %.3e m, final speed %.3e rad/s "
                    "(information, not judged)\n",
                    rep.open_loop_max_waypoint_miss,
                    worst_visit(rep.open_loop_worst_waypoint_id, rep.open_loop_worst_waypoint_visit,
                                rep.open_loop_worst_waypoint_time)
                        .c_str(),
                    rep.open_loop_goal_miss, rep.open_loop_final_speed);
      std::printf("peak torque:      |tau1| %.6g, |tau2| %.6g N m (over the samples)\n", rep.peak_torque[0],
                  rep.peak_torque[1]);
      std::printf("peak speed:       |qd1| %.6g, |qd2| %.6g rad/s (over the samples)\n", rep.peak_speed[0],
                  rep.peak_speed[1]);
      const JointLimits& limits = r.instance.robot.limits;
      const double limit_tol = args->options.limit_relative_tolerance;
      if (rep.torque_limit) print_limit("torque limit", "N m", *rep.torque_limit, false, true, limit_tol);
      if (rep.speed_limit) print_limit("speed limit", "rad/s", *rep.speed_limit, false, true, limit_tol);
      if (rep.position_limit) {
        bool closed = false;
        for (int j = 0; j < 2; ++j)
          closed = closed || (std::isfinite(limits.position_lower[j]) && std::isfinite(limits.position_upper[j]));
        print_limit("position limit", "rad", *rep.position_limit, true, closed, limit_tol);
      }
      if (!limits.any()) std::printf("limits:           none\n");
      std::printf("verdict:          %s\n", rep.passed ? "PASS" : "FAIL");
    }
    for (const auto& f : rep.failures) std::cerr << "multigoal verify: " << f << '\n';
    return rep.passed ? kExitSolved : kExitNoSolution;
  };
}

}  // namespace multigoal::cli
