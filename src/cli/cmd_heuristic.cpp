#include <cstdio>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "heuristic/heuristic.hpp"

namespace multigoal::cli {

namespace {
struct HeuristicArgs {
  std::string instance_path, out;
  HeuristicOptions options;
  bool quiet = false;
};
}  // namespace

Action register_heuristic(CLI::App& root) {
  auto args = std::make_shared<HeuristicArgs>();
  CLI::App* cmd = root.add_subcommand(
      "heuristic", "The paper's biased-randomised multi-start, then (by default) local search over visit orders");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  add_option_flags(cmd, heuristic_option_table(), args->options);
  cmd->add_option("--out", args->out, "Write the result JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    args->options.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    HeuristicProgress progress;
    if (!args->quiet) {
      progress.multistart = [](const std::string& line) { std::cerr << "[multistart] " << line << std::endl; };
      progress.improve = [](const std::string& line) { std::cerr << "[improve] " << line << std::endl; };
    }
    const Result r = run_heuristic(instance, args->options, progress);
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->quiet) {
      std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
      std::printf("method:        %s\n", r.method.c_str());
      std::printf("status:        %s\n", to_string(r.status));
      if (has_solution(r.status)) {
        std::printf("order:         %s\n", format_order(r.order).c_str());
        std::printf("energy:        %.6f N^2 m^2 s\n", r.energy);
      } else {
        // The first-ranked candidate, which no solve reached: an order, not an answer.
        std::printf("order:         none solved (the best-ranked candidate was %s)\n", format_order(r.order).c_str());
        std::printf("energy:        none (%s)\n", to_string(r.status));
      }
      const int lost = r.extra.value("task_failures", nlohmann::json::object()).value("count", 0);
      if (lost > 0) std::printf("lost tasks:    %d (worker failures; see task_failures in the result)\n", lost);
      if (r.extra.contains("limits")) {
        const auto& l = r.extra["limits"];
        const auto& free = l["unlimited_search"];
        std::printf("without limits: %s (the order search without the joint limits); %d of its %d best orders "
                    "feasible with them, %d infeasible\n",
                    free["energy"].is_number() ? format_value(free["energy"].get<double>()).c_str() : "none",
                    l.value("starts_feasible", 0), l.value("starts_solved", 0), l.value("starts_infeasible", 0));
      }
      if (args->options.improve) {
        const auto& paper = r.extra["paper_faithful"];
        if (paper["energy"].is_number()) {
          const double e0 = paper["energy"].get<double>();
          std::printf(r.extra.contains("limits")
                          ? "limited start: %.6f (the best of those orders, both stages' %d NLP solves, %.3f s); "
                            "improvement %.2f%%\n"
                          : "multi-start:   %.6f (paper's steps 1-6, %d NLP solves, %.3f s); improvement %.2f%%\n",
                      e0, paper.value("nlp_solves", 0), paper.value("wall_time_s", 0.0), 100.0 * (e0 - r.energy) / e0);
        }
        const auto& stats = r.extra["local_search"];
        std::printf("local search:  %d NLP solves, %zu improvements, stopped: %s\n", stats.value("nlp_solves", 0),
                    r.extra["improvements"].size(), stats.value("stop_reason", "").c_str());
      } else {
        std::printf("best rank:     %d by turning angle\n", r.extra.value("best_rank", -1));
      }
      const auto& s = r.extra["candidate_summary"];
      std::printf("candidates:    %d generated, %d distinct", s.value("orders_generated", 0), s.value("distinct_orders", 0));
      if (s.value("unsolved", 0) > 0)
        std::printf("; of those solved, %d infeasible, %d without a solution in all", s.value("infeasible", 0),
                    s.value("unsolved", 0));
      std::printf("\n");
      std::printf("NLP solves:    %d\n", r.nlp_solves);
      std::printf("wall time:     %.3f s\n", r.wall_time_s);
    }
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
