#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "verify.hpp"

namespace multigoal::cli {

namespace {
struct VerifyArgs {
  std::string result_path;
  VerifyOptions options;
  bool json = false;
};
}  // namespace

Action register_verify(CLI::App& root) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = root.add_subcommand(
      "verify", "Replay a result's torques through the forward dynamics (RK4) and check it independently");
  cmd->add_option("result", args->result_path, "Result JSON file")->required();
  cmd->add_option("--waypoint-tol", args->options.waypoint_tolerance, "Largest waypoint miss [m]")
      ->capture_default_str();
  cmd->add_option("--goal-tol", args->options.goal_tolerance, "Largest goal miss [m]")->capture_default_str();
  cmd->add_option("--speed-tol", args->options.final_speed_tolerance, "Largest final joint speed [rad/s]")
      ->capture_default_str();
  cmd->add_option("--energy-tol", args->options.energy_relative_tolerance, "Largest relative energy error")
      ->capture_default_str();
  cmd->add_option("--substeps", args->options.substeps, "RK4 steps per sample interval")->capture_default_str();
  cmd->add_flag("--json", args->json, "Print the report as JSON");

  return [args]() {
    const Result r = load_result(args->result_path);
    const VerifyReport rep = verify_result(r, args->options);
    if (args->json) {
      std::cout << verify_report_to_json(rep).dump(2) << '\n';
    } else {
      std::printf("result:           %s (%s, %s)\n", args->result_path.c_str(), r.method.c_str(), to_string(r.status));
      std::printf("waypoint miss:    %.3e m (worst: waypoint %d; tolerance %.1e)\n", rep.max_waypoint_miss,
                  rep.worst_waypoint_id, args->options.waypoint_tolerance);
      std::printf("goal miss:        %.3e m (tolerance %.1e)\n", rep.goal_miss, args->options.goal_tolerance);
      std::printf("final speed:      %.3e rad/s (tolerance %.1e)\n", rep.final_speed,
                  args->options.final_speed_tolerance);
      std::printf("energy:           reported %.6f, from torque samples %.6f (relative error %.2e; tolerance %.1e)\n",
                  rep.energy_reported, rep.energy_recomputed, rep.energy_relative_error,
                  args->options.energy_relative_tolerance);
      std::printf("verdict:          %s\n", rep.passed ? "PASS" : "FAIL");
    }
    for (const auto& f : rep.failures) std::cerr << "multigoal verify: " << f << '\n';
    return rep.passed ? kExitSolved : kExitNoSolution;
  };
}

}  // namespace multigoal::cli
