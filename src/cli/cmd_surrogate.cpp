// `multigoal surrogate`: the cheap energy estimate of one order, or a study of how well
// its ranking of orders agrees with the fixed-order NLP's energies.

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "energy_surrogate.hpp"
#include "fixed_order_solver.hpp"
#include "result.hpp"
#include "surrogate_study.hpp"

namespace multigoal::cli {

namespace {

struct SurrogateArgs {
  std::string instance_path, order, out;
  int study = 0;
  std::uint64_t seed = 20261214;
  int jobs = 0;
  SurrogateOptions options;
  FixedOrderOptions nlp;
  bool quiet = false;
};

int run_one(const SurrogateArgs& args, const Instance& instance) {
  const std::vector<int> order = parse_order(instance, args.order);
  const SurrogateEstimate e = estimate_energy(instance, order, args.options);
  if (!args.out.empty()) {
    nlohmann::json j = surrogate_estimate_to_json(e);
    j["instance"] = instance.name;
    j["method"] = "surrogate";
    j["order"] = order;
    j["options"] = args.options.to_json();
    write_json_file(args.out, j);
  }
  if (!args.quiet) {
    std::printf("instance:      %s (%zu waypoints, t_final %.3g s)\n", instance.name.c_str(),
                instance.waypoints.size(), instance.t_final);
    std::printf("order:         %s\n", format_order(order).c_str());
    std::printf("status:        %s (nlopt: %s)\n", to_string(e.status), e.nlopt_result.c_str());
    std::printf("energy:        %.6f N^2 m^2 s (uniform durations: %.6f)\n", e.energy, e.uniform_energy);
    std::printf("passage times:");
    for (double t : e.passage_times) std::printf(" %.4f", t);
    std::printf("\nevaluations:   %d\n", e.evaluations);
    std::printf("wall time:     %.6f s\n", e.wall_time_s);
  }
  if (!has_solution(e.status)) std::cerr << "multigoal surrogate: " << to_string(e.status) << '\n';
  return exit_code(e.status);
}

void print_agreement(const char* label, const RankAgreement& a) {
  std::printf("%-11s %3d orders: Spearman %6.3f, Kendall tau %6.3f, pairs ordered correctly %5.1f%%, NLP-best in surrogate top",
              label, a.items, a.spearman, a.kendall_tau, 100.0 * a.pairs_ordered_correctly);
  for (std::size_t i = 0; i < a.top_k_sizes.size(); ++i)
    std::printf("%s%d %s", i ? ", " : " ", a.top_k_sizes[i], a.best_in_top_k[i] ? "yes" : "no");
  std::printf("\n");
}

int run_study(const SurrogateArgs& args, const Instance& instance) {
  SurrogateStudyOptions options;
  options.orders = args.study;
  options.seed = args.seed;
  options.jobs = args.jobs;
  options.surrogate = args.options;
  options.nlp = args.nlp;
  ProgressSink progress;
  if (!args.quiet) progress = [](const std::string& line) { std::cerr << "[surrogate] " << line << std::endl; };
  const SurrogateStudyResult r = run_surrogate_study(instance, options, progress);

  if (!args.out.empty()) write_json_file(args.out, surrogate_study_to_json(r));
  if (!args.quiet) {
    const int n = static_cast<int>(r.rows.size()), candidates = r.candidate_orders();
    std::printf("instance:    %s (%zu waypoints), %d orders (%d multi-start candidates, %d random), seed %llu\n",
                instance.name.c_str(), instance.waypoints.size(), n, candidates, n - candidates,
                static_cast<unsigned long long>(args.seed));
    std::printf("pairs:       %d with both energies (NLP failures %d, surrogate failures %d)\n", r.pairs,
                r.nlp_failures, r.surrogate_failures);
    if (r.all) {
      print_agreement("all", *r.all);
      if (r.candidates) print_agreement("candidates", *r.candidates);
      if (r.random) print_agreement("random", *r.random);
      std::printf("surrogate / NLP energy: median %.3f; surrogate below NLP in %d of %d\n", r.median_surrogate_over_nlp,
                  r.surrogate_below_nlp, r.pairs);
    }
    std::printf("time:        surrogate median %.3f ms per order, NLP median %.3f s\n", 1e3 * r.median_surrogate_time_s,
                r.median_nlp_time_s);
  }
  if (!r.all) std::cerr << "multigoal surrogate: fewer than two orders have both energies\n";
  return r.all ? kExitSolved : kExitNoSolution;
}

}  // namespace

Action register_surrogate(CLI::App& root) {
  auto args = std::make_shared<SurrogateArgs>();
  auto& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "surrogate", "Cheap energy estimate of a visit order (spline through the IK points, durations by NLopt), "
                   "or a study of its ranking against the NLP");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  CLI::Option* order = cmd->add_option("--order", args->order, "Visit order: waypoint ids (12,11,10,...) or reference:NAME");
  CLI::Option* study = cmd->add_option("--study", args->study,
                                       "Rank study: N orders (half the multi-start's best candidates, half random), "
                                       "each by the surrogate and by the NLP");
  order->excludes(study);
  cmd->add_option("--seed", args->seed, "Seed of the study's orders")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker processes for the study's NLPs (0: number of cores)")->capture_default_str();
  cmd->add_option("--min-phase", o.min_phase_duration, "Shortest time between two visits [s] (surrogate and NLP)")
      ->capture_default_str();
  cmd->add_option("--quadrature-points", o.quadrature_points, "Gauss-Legendre points per phase")->capture_default_str();
  cmd->add_option("--max-evaluations", o.max_evaluations, "Energy evaluations NLopt may spend per order")
      ->capture_default_str();
  cmd->add_option("--segments", args->nlp.segments, "Collocation segments per phase of the study's NLPs")
      ->capture_default_str();
  cmd->add_option("--time-limit", args->nlp.nlp.time_limit_s, "Wall-clock limit per study NLP [s] (0: none)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Write the estimate, or the study's pairs, as JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    if (args->order.empty() == (args->study == 0)) throw InputError("surrogate: give exactly one of --order and --study N");
    if (args->study != 0 && (args->study < 2 || args->study > 100000))
      throw InputError("--study must be in [2, 100000], got " + std::to_string(args->study));
    if (args->jobs < 0 || args->jobs > 256) throw InputError("--jobs must be in [0, 256] (0 = cores), got " + std::to_string(args->jobs));
    args->options.validate(instance);
    args->nlp.min_phase_duration = args->options.min_phase_duration;
    args->nlp.validate(instance);
    if (!args->out.empty()) check_writable(args->out);
    return args->study ? run_study(*args, instance) : run_one(*args, instance);
  };
}

}  // namespace multigoal::cli
