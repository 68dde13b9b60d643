#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "multistart.hpp"

namespace multigoal::cli {

namespace {
struct HeuristicArgs {
  std::string instance_path, out;
  MultistartOptions options;
  bool quiet = false;
};
}  // namespace

Action register_heuristic(CLI::App& root) {
  auto args = std::make_shared<HeuristicArgs>();
  auto& o = args->options;
  CLI::App* cmd = root.add_subcommand("heuristic", "The paper's biased-randomised multi-start: visit order and motion");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  cmd->add_option("--seed", o.candidates.seed, "Random seed")->capture_default_str();
  cmd->add_option("--alpha", o.candidates.alpha, "Bias of the segment selection (step 2)")->capture_default_str();
  cmd->add_option("--beta", o.candidates.beta, "Bias of the joins (step 3)")->capture_default_str();
  cmd->add_option("--segment-rounds", o.candidates.segment_rounds, "Rounds of step 2")->capture_default_str();
  cmd->add_option("--join-rounds", o.candidates.join_rounds, "Rounds of step 3 per round of step 2")
      ->capture_default_str();
  cmd->add_option("--nlp-top", o.nlp_top, "Candidates solved, smallest turning angle first")->capture_default_str();
  cmd->add_option("--angle-tol", o.candidates.angle_tolerance_deg, "Segment angle tolerance [deg] (0: collinear)")
      ->capture_default_str();
  cmd->add_flag("--sub-segments,!--whole-lines", o.candidates.include_sub_segments,
               "Step 2 may also choose runs of >= 3 consecutive points of a line (default), or only whole lines");
  cmd->add_option("--jobs", o.jobs, "Worker processes (0: number of cores)")->capture_default_str();
  cmd->add_option("--time-limit", o.time_limit_s, "Wall-clock limit for the whole run [s] (0: none)")
      ->capture_default_str();
  cmd->add_option("--segments", o.solve.segments, "Collocation segments per phase")->capture_default_str();
  cmd->add_option("--out", args->out, "Write the result JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    args->options.validate(instance);
    if (!args->out.empty()) check_writable(args->out);
    ProgressSink progress;
    if (!args->quiet) progress = [](const std::string& line) { std::cerr << "[multistart] " << line << std::endl; };
    const Result r = run_multistart(instance, args->options, progress);
    if (!args->out.empty()) write_json_file(args->out, result_to_json(r));
    if (!args->quiet) {
      std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
      std::printf("status:        %s\n", to_string(r.status));
      std::printf("order:         %s\n", format_order(r.order).c_str());
      if (has_solution(r.status)) std::printf("energy:        %.6f N^2 m^2 s (rank %d by turning angle)\n", r.energy,
                                              r.extra.value("best_rank", -1));
      const auto& s = r.extra["candidate_summary"];
      std::printf("candidates:    %d generated, %d distinct, %d solved by NLP\n", s.value("orders_generated", 0),
                  s.value("distinct_orders", 0), r.nlp_solves);
      std::printf("wall time:     %.3f s\n", r.wall_time_s);
    }
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
