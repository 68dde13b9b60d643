// `multigoal surrogate`: the cheap energy estimate of one order, or a study of how well
// its ranking of orders agrees with the fixed-order NLP's energies.

#include <cstdio>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "heuristic/surrogate_study.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal::cli {

namespace {

struct SurrogateArgs {
  std::string instance_path, order, out;
  SurrogateStudyOptions study;  // its surrogate options are the single estimate's too
  bool quiet = false;
};

int run_one(const SurrogateArgs& args, const Instance& instance) {
  const std::vector<int> order = parse_order(instance, args.order);
  const SurrogateEstimate e = estimate_energy(instance, order, args.study.surrogate);
  if (!args.out.empty()) {
    nlohmann::json j = surrogate_estimate_to_json(e);
    j["instance"] = instance.name;
    j["method"] = "surrogate";
    j["order"] = order;
    j["options"] = args.study.surrogate.to_json();
    write_json_file_or_rescue(args.out, j);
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
  ProgressSink progress;
  if (!args.quiet) progress = [](const std::string& line) { std::cerr << "[surrogate] " << line << std::endl; };
  const SurrogateStudyResult r = run_surrogate_study(instance, args.study, progress);

  if (!args.out.empty()) write_json_file_or_rescue(args.out, surrogate_study_to_json(r));
  if (!args.quiet) {
    const int n = static_cast<int>(r.rows.size()), candidates = r.candidate_orders();
    std::printf("instance:    %s (%zu waypoints), %d orders (%d multi-start candidates, %d random), seed %llu\n",
                instance.name.c_str(), instance.waypoints.size(), n, candidates, n - candidates,
                static_cast<unsigned long long>(args.study.seed));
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
  CLI::App* cmd = root.add_subcommand(
      "surrogate", "Cheap energy estimate of a visit order (spline through the IK points, durations by NLopt), "
                   "or a study of its ranking against the NLP");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  CLI::Option* order = cmd->add_option("--order", args->order, "Visit order: waypoint ids (12,11,10,...) or reference:NAME");
  add_option_flags(cmd, surrogate_study_option_table(), args->study);
  order->excludes(cmd->get_option("--study"));
  cmd->add_option("--out", args->out, "Write the estimate, or the study's pairs, as JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    SurrogateStudyOptions& study = args->study;
    if (args->order.empty() == (study.orders == 0)) throw InputError("surrogate: give exactly one of --order and --study N");
    // The NLPs' shortest phase is the surrogate's (one --min-phase for both).
    study.nlp.min_phase_duration = study.surrogate.min_phase_duration;
    if (study.orders != 0) {
      study.validate(instance);
    } else {
      surrogate_study_option_table().validate(study);  // the study's flags, when given anyway
      study.surrogate.validate(instance);
    }
    if (!args->out.empty()) check_output_file(args->out);
    return args->study.orders ? run_study(*args, instance) : run_one(*args, instance);
  };
}

}  // namespace multigoal::cli
