#include <cstdio>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal::cli {

namespace {
struct SolveArgs {
  std::string instance_path, order, out;
  FixedOrderOptions options;
  bool quiet = false;
};

void print_summary(const Result& r) {
  std::printf("instance:      %s (%zu waypoints, t_final %.3g s)\n", r.instance.name.c_str(),
              r.instance.waypoints.size(), r.instance.t_final);
  std::printf("order:         %s\n", format_order(r.order).c_str());
  std::printf("status:        %s (ipopt: %s)\n", to_string(r.status), r.solver.ipopt_status.c_str());
  if (has_solution(r.status)) std::printf("energy:        %.6f N^2 m^2 s\n", r.energy);
  else std::printf("energy:        none (no solution)\n");
  std::printf("passage times:");
  for (double t : r.passage_times) std::printf(" %.4f", t);
  std::printf("%s\n", r.passage_times.empty() ? " none" : "");
  std::printf("iterations:    %d (%d NLP solve%s)\n", r.solver.iterations, r.nlp_solves,
              r.nlp_solves == 1 ? "" : "s");
  if (r.solver.mesh) std::printf("mesh:          %s\n", describe_mesh(*r.solver.mesh).c_str());
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
}  // namespace

Action register_solve(CLI::App& root) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd = root.add_subcommand("solve", "Energy-optimal motion through the waypoints in a given order");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  cmd->add_option("--order", args->order, "Visit order: waypoint ids, comma-separated (12,11,10,...), or reference:NAME")
      ->required();
  add_option_flags(cmd, fixed_order_option_table(), args->options);
  cmd->add_option("--out", args->out, "Write the result JSON here");
  cmd->add_flag("--quiet", args->quiet, "No summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    const std::vector<int> order = parse_order(instance, args->order);
    args->options.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    Result r = solve_fixed_order(instance, order, args->options);
    if (args->order.rfind("reference:", 0) == 0) r.order_source = args->order;
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->quiet) print_summary(r);
    if (!has_solution(r.status))
      std::cerr << "multigoal solve: no solution: " << to_string(r.status) << '\n';
    else if (r.status == Status::Inaccurate)
      std::cerr << "multigoal solve: inaccurate: the energy is not to be trusted, mesh "
                << describe_mesh(*r.solver.mesh) << '\n';
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
