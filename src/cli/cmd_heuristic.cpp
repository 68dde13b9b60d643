#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "fixed_order_solver.hpp"
#include "local_search.hpp"
#include "multistart.hpp"

namespace multigoal::cli {

namespace {
struct HeuristicArgs {
  std::string instance_path, out;
  MultistartOptions options;
  LocalSearchOptions improve;
  bool improve_on = true;
  double improve_share = 0.5;
  std::string neighbourhoods = "2opt,oropt,swap";
  std::string ranking = "surrogate";
  std::string guess = "surrogate";
  bool primal_warm_start = false;
  bool quiet = false;
};

// "2opt,oropt,swap" (any non-empty subset, any order) into the neighbourhood flags.
void parse_neighbourhoods(const std::string& text, NeighbourhoodOptions& hood) {
  hood.reversals = hood.run_moves = hood.swaps = false;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "2opt") hood.reversals = true;
    else if (item == "oropt") hood.run_moves = true;
    else if (item == "swap") hood.swaps = true;
    else throw InputError("--ls-neighbourhoods: '" + item + "' is not one of 2opt, oropt, swap");
  }
}
}  // namespace

Action register_heuristic(CLI::App& root) {
  auto args = std::make_shared<HeuristicArgs>();
  auto& o = args->options;
  auto& ls = args->improve;
  CLI::App* cmd = root.add_subcommand(
      "heuristic", "The paper's biased-randomised multi-start, then (by default) local search over visit orders");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  cmd->add_option("--seed", o.candidates.seed, "Random seed (candidates and perturbations)")->capture_default_str();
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
  add_mesh_options(cmd, o.solve.mesh);
  cmd->add_flag("--surrogate-guess", o.surrogate_guess,
                "Start the multi-start's NLPs from the surrogate's durations (beyond the paper; fewer iterations)");
  cmd->add_flag("--improve,!--paper-only", args->improve_on,
                "Improve the multi-start's orders by local search (default), or stop after the paper's steps 1-6");
  cmd->add_option("--improve-time", ls.time_limit_s, "Wall-clock limit for the local search [s] (0: none)")
      ->capture_default_str();
  cmd->add_option("--improve-share", args->improve_share,
                  "With --time-limit: the share of it kept for the local search (the multi-start gets the rest)")
      ->capture_default_str();
  cmd->add_option("--ls-starts", ls.starts, "Distinct multi-start orders improved, best first")->capture_default_str();
  cmd->add_option("--ls-restarts", ls.restarts, "Perturbations in a row without a new best before stopping")
      ->capture_default_str();
  cmd->add_option("--ls-neighbourhoods", args->neighbourhoods, "Moves, comma-separated: 2opt, oropt, swap")
      ->capture_default_str();
  cmd->add_option("--ls-max-run", ls.neighbourhoods.max_run, "Longest run an or-opt move carries (1-3)")
      ->capture_default_str();
  cmd->add_option("--ls-max-neighbours", ls.max_neighbours,
                  "Neighbours tried per step, best ranked first (0: all)")
      ->capture_default_str();
  cmd->add_option("--ls-kick-candidates", ls.kick_candidates,
                  "Random double bridges drawn per perturbation; the surrogate's best is kept (surrogate ranking)")
      ->capture_default_str();
  cmd->add_option("--ls-batch", ls.batch,
                  "Neighbours solved before the first decision of a step (then 2x, 4x, 8x); not tied to --jobs")
      ->capture_default_str();
  cmd->add_option("--ls-ranking", args->ranking, "Neighbour ranking: surrogate, length, turning, enumeration")
      ->capture_default_str();
  cmd->add_option("--ls-surrogate-pool", ls.surrogate_pool,
                  "Neighbours per step estimated by the surrogate, shortest paths first (0: 1100 / N within [20, 60])")
      ->capture_default_str();
  cmd->add_option("--ls-surrogate-searches", ls.surrogate_searches,
                  "Surrogate-only iterated local searches before the NLP perturbations (0: none)")
      ->capture_default_str();
  cmd->add_option("--ls-surrogate-budget", ls.surrogate_budget,
                  "Surrogate evaluations per such search (0: 360000 / N^2 within [100, 2000])")
      ->capture_default_str();
  cmd->add_option("--ls-min-improvement", ls.min_improvement, "Relative energy decrease that counts as better")
      ->capture_default_str();
  cmd->add_option("--ls-guess", args->guess,
                  "Initial guess of each NLP: surrogate (its durations), warm (the current solution), spline")
      ->capture_default_str();
  cmd->add_flag("--ls-primal-warm-start", args->primal_warm_start,
                "With --ls-guess warm: the primal point only (default: primal and dual)");
  cmd->add_option("--out", args->out, "Write the result JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    MultistartOptions& ms = args->options;
    LocalSearchOptions& ls = args->improve;
    ms.validate(instance);
    if (args->improve_on) {
      parse_neighbourhoods(args->neighbourhoods, ls.neighbourhoods);
      ls.ranking = neighbour_ranking_from_string(args->ranking);
      ls.guess = initial_guess_from_string(args->guess);
      ls.dual_warm_start = !args->primal_warm_start;
      ls.seed = ms.candidates.seed;
      ls.jobs = ms.jobs;
      ls.solve = ms.solve;
      if (!(args->improve_share > 0.0 && args->improve_share < 1.0))
        throw InputError("--improve-share must be in (0, 1), got " + std::to_string(args->improve_share));
      ls.validate(instance);
    }
    if (!args->out.empty()) check_writable(args->out);

    const double began = monotonic_seconds();
    const double whole_limit = ms.time_limit_s;
    if (args->improve_on && whole_limit > 0) ms.time_limit_s = whole_limit * (1.0 - args->improve_share);
    ProgressSink say_multistart, say_improve;
    if (!args->quiet) {
      say_multistart = [](const std::string& line) { std::cerr << "[multistart] " << line << std::endl; };
      say_improve = [](const std::string& line) { std::cerr << "[improve] " << line << std::endl; };
    }
    Result r = run_multistart(instance, ms, say_multistart);
    if (args->improve_on) r = improve_multistart(instance, r, ls, say_improve, whole_limit > 0 ? began + whole_limit : 0.0);
    if (!args->out.empty()) write_json_file(args->out, result_to_json(r));
    if (!args->quiet) {
      std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
      std::printf("method:        %s\n", r.method.c_str());
      std::printf("status:        %s\n", to_string(r.status));
      std::printf("order:         %s\n", format_order(r.order).c_str());
      if (has_solution(r.status)) std::printf("energy:        %.6f N^2 m^2 s\n", r.energy);
      if (args->improve_on) {
        const auto& paper = r.extra["paper_faithful"];
        if (paper["energy"].is_number()) {
          const double e0 = paper["energy"].get<double>();
          std::printf("multi-start:   %.6f (paper's steps 1-6, %d NLP solves, %.3f s); improvement %.2f%%\n", e0,
                      paper.value("nlp_solves", 0), paper.value("wall_time_s", 0.0), 100.0 * (e0 - r.energy) / e0);
        }
        const auto& stats = r.extra["local_search"];
        std::printf("local search:  %d NLP solves, %zu improvements, stopped: %s\n", stats.value("nlp_solves", 0),
                    r.extra["improvements"].size(), stats.value("stop_reason", "").c_str());
      } else {
        std::printf("best rank:     %d by turning angle\n", r.extra.value("best_rank", -1));
      }
      const auto& s = r.extra["candidate_summary"];
      std::printf("candidates:    %d generated, %d distinct\n", s.value("orders_generated", 0),
                  s.value("distinct_orders", 0));
      std::printf("NLP solves:    %d\n", r.nlp_solves);
      std::printf("wall time:     %.3f s\n", r.wall_time_s);
    }
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
