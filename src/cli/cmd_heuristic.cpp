#include <cmath>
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

void print_heuristic_summary(const Result& r) {
  const auto* local = report_as<LocalSearchReport>(r);
  const MultistartReport* starts = local ? &local->starts : report_as<MultistartReport>(r);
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
  const std::size_t lost = (starts ? starts->task_failures.size() : 0) + (local ? local->stats.task_failures.size() : 0);
  if (lost > 0) std::printf("lost tasks:    %zu (worker failures; see task_failures in the result)\n", lost);
  if (local && local->limits) {
    const LimitedSearchRecord& l = *local->limits;
    std::printf("without limits: %s (the order search without the joint limits); %d of its %d best orders "
                "feasible with them, %d infeasible\n",
                has_solution(l.unlimited_search.status) ? format_value(l.unlimited_search.energy).c_str() : "none",
                l.starts_feasible, l.starts_solved, l.starts_infeasible);
  }
  if (local) {
    const StageSummary& paper = local->paper_faithful;
    if (has_solution(paper.status) && std::isfinite(paper.energy)) {
      const double e0 = paper.energy;
      std::printf(local->limits ? "limited start: %.6f (the best of those orders, both stages' %d NLP solves, %.3f s); "
                                  "improvement %.2f%%\n"
                                : "multi-start:   %.6f (paper's steps 1-6, %d NLP solves, %.3f s); improvement %.2f%%\n",
                  e0, paper.nlp_solves, paper.wall_time_s, 100.0 * (e0 - r.energy) / e0);
    }
    std::printf("local search:  %d NLP solves, %zu improvements, stopped: %s\n", local->stats.nlp_solves,
                local->improvements.size(), local->stats.stop_reason.c_str());
    const std::optional<RecentGain> g = local->recent_gain();
    if (r.search == SearchOutcome::Complete)
      std::printf("outlook:       ended by its own rule: more time would not change this answer (another --seed "
                  "might)\n");
    else if (g)
      std::printf("outlook:       stopped short; its last %.0f s gained %.2f%%: %s\n", g->window_s,
                  100.0 * g->relative_gain,
                  g->relative_gain <= 1e-3                ? "nearly settled, more time would likely change little"
                  : r.search == SearchOutcome::SolveLimit ? "still improving, a larger --ls-max-solves would likely pay"
                                                          : "still improving, a longer --improve-time would likely pay");
  } else if (starts) {
    std::printf("best rank:     %d by turning angle\n", starts->best_rank);
  }
  if (starts) {
    const CandidateListSummary& s = starts->summary;
    std::printf("candidates:    %d generated, %d distinct", s.list.orders_generated, s.list.distinct_orders);
    if (s.unsolved > 0)
      std::printf("; of those solved, %d infeasible, %d without a solution in all", s.infeasible, s.unsolved);
    std::printf("\n");
  }
  std::printf("NLP solves:    %d\n", r.nlp_solves);
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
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
    if (!args->quiet) print_heuristic_summary(r);
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
