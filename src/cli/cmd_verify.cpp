#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "option_flags.hpp"
#include "verify.hpp"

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
      std::printf("energy:           reported %.6f, from torque samples %.6f (relative error %.2e; tolerance %.1e)\n",
                  rep.energy_reported, rep.energy_recomputed, rep.energy_relative_error,
                  args->options.energy_relative_tolerance);
      if (per_phase)
        std::printf("open loop:        waypoint miss %.3e m (worst: %s), goal miss %.3e m, final speed %.3e rad/s "
                    "(information, not judged)\n",
                    rep.open_loop_max_waypoint_miss,
                    worst_visit(rep.open_loop_worst_waypoint_id, rep.open_loop_worst_waypoint_visit,
                                rep.open_loop_worst_waypoint_time)
                        .c_str(),
                    rep.open_loop_goal_miss, rep.open_loop_final_speed);
      std::printf("verdict:          %s\n", rep.passed ? "PASS" : "FAIL");
    }
    for (const auto& f : rep.failures) std::cerr << "multigoal verify: " << f << '\n';
    return rep.passed ? kExitSolved : kExitNoSolution;
  };
}

}  // namespace multigoal::cli
