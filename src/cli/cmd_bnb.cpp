#include <cstdio>
#include <iostream>
#include <memory>

#include "branch_and_bound.hpp"
#include "commands.hpp"

namespace multigoal::cli {

namespace {
struct BnbArgs {
  std::string instance_path, out;
  std::string branching = "next-visit", node_selection = "dive", incumbent = "none";
  BranchAndBoundOptions options;
  bool quiet = false;
};

void print_summary(const Result& r) {
  const auto& e = r.extra;
  auto number = [&](const char* key) { return e[key].is_number() ? e[key].get<double>() : NAN; };
  std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
  std::printf("termination:   %s\n", e.value("termination", "").c_str());
  std::printf("status:        %s\n", to_string(r.status));
  if (has_solution(r.status)) {
    std::printf("order:         %s\n", format_order(r.order).c_str());
    std::printf("energy:        %.6f N^2 m^2 s (found at %.1f s)\n", r.energy, number("time_to_incumbent_s"));
  } else {
    std::printf("energy:        none (no incumbent)\n");
  }
  std::printf("best bound:    %.6f (relaxation value, not a certificate); gap %.2f%%\n", number("best_bound"),
              100 * number("gap"));
  std::printf("nodes:         %ld processed, %ld open, %ld pruned, %ld relaxation failures\n", e.value("nodes", 0L),
              e.value("open_nodes", 0L), e.value("pruned_nodes", 0L), e.value("relaxation_failures", 0L));
  std::printf("NLP solves:    %d (%ld distinct orders)\n", r.nlp_solves, e.value("orders_solved", 0L));
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
}  // namespace

Action register_bnb(CLI::App& root) {
  auto args = std::make_shared<BnbArgs>();
  auto& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "bnb", "In-house NLP branch-and-bound over the waypoint-assignment variables (pseudo-optimal: the relaxation "
             "is non-convex)");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  cmd->add_option("--branching", args->branching,
                  "next-visit (fix the next visit: nodes are partial orders) or most-fractional (b_kj nearest 0.5)")
      ->capture_default_str();
  cmd->add_option("--node-selection", args->node_selection,
                  "depth-first, best-bound, or dive (favourite child of the last expanded node, else best bound)")
      ->capture_default_str();
  cmd->add_option("--incumbent", args->incumbent, "none, or multistart (run the heuristic first; its time counts)")
      ->capture_default_str();
  cmd->add_option("--time-limit", o.time_limit_s, "Wall-clock limit for the whole run [s] (0: none)")
      ->capture_default_str();
  cmd->add_option("--node-limit", o.node_limit, "Nodes processed (0: none)")->capture_default_str();
  cmd->add_option("--jobs", o.jobs, "Worker processes solving relaxations and orders")->capture_default_str();
  cmd->add_option("--segments", o.setup.segments, "Collocation segments per phase")->capture_default_str();
  add_mesh_options(cmd, o.mesh);
  cmd->add_option("--log-interval", o.log_interval_s, "Seconds between progress lines")->capture_default_str();
  cmd->add_option("--seed", o.multistart.candidates.seed, "Seed of the multi-start incumbent")->capture_default_str();
  cmd->add_option("--out", args->out, "Write the result JSON here (also on a time limit or SIGINT)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    BranchAndBoundOptions& o = args->options;
    o.branching = branching_from_string(args->branching);
    o.node_selection = node_selection_from_string(args->node_selection);
    o.incumbent = incumbent_source_from_string(args->incumbent);
    o.multistart.jobs = o.jobs;
    o.validate(instance);
    if (!args->out.empty()) check_writable(args->out);
    std::function<void(const std::string&)> log;
    if (!args->quiet) log = [](const std::string& line) { std::cerr << "[bnb] " << line << std::endl; };
    const Result r = run_branch_and_bound(instance, o, log);
    if (!args->out.empty()) write_json_file(args->out, result_to_json(r));
    if (!args->quiet) print_summary(r);
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
