#include <cstdio>
#include <iostream>
#include <memory>

#include "branch_and_bound.hpp"
#include "commands.hpp"
#include "file_write.hpp"
#include "number_format.hpp"
#include "option_flags.hpp"

namespace multigoal::cli {

namespace {
struct BnbArgs {
  std::string instance_path, out, certificate;
  BranchAndBoundOptions options;
  bool quiet = false;
};

void print_summary(const Result& r) {
  const auto& e = r.extra;
  auto number = [&](const char* key) { return e[key].is_number() ? e[key].get<double>() : NAN; };
  std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
  const bool subset = e["options"].value("bound", "") == "subset";
  std::printf("search:        %s%s\n", r.search ? to_string(*r.search) : "-",
              r.search != SearchOutcome::Complete ? ""
              : subset ? " (tree exhausted: optimal as far as each fixed-order NLP reached its global optimum)"
                       : " (tree exhausted; relaxations solved locally: pseudo-optimal)");
  std::printf("status:        %s (the solve of its order)\n", to_string(r.status));
  if (has_solution(r.status)) {
    std::printf("order:         %s\n", format_order(r.order).c_str());
    std::printf("energy:        %.6f N^2 m^2 s (found at %.1f s)\n", r.energy, number("time_to_incumbent_s"));
  } else {
    std::printf("energy:        none (no incumbent)\n");
  }
  if (subset)
    std::printf("best bound:    %s (subset bound; root %s); gap %s\n", format_value(number("best_bound")).c_str(),
                format_value(number("root_bound")).c_str(), format_gap(number("gap")).c_str());
  else
    std::printf("best bound:    %s (relaxation value, not a certificate); gap %s\n",
                format_value(number("best_bound")).c_str(), format_gap(number("gap")).c_str());
  std::printf("nodes:         %ld processed, %ld open, %ld pruned, %ld relaxation failures\n", e.value("nodes", 0L),
              e.value("open_nodes", 0L), e.value("pruned_nodes", 0L), e.value("relaxation_failures", 0L));
  std::printf("NLP solves:    %d (%ld distinct orders)\n", r.nlp_solves, e.value("orders_solved", 0L));
  if (r.search != SearchOutcome::Complete && e.contains("tree_estimate")) {
    const auto& t = e["tree_estimate"];
    if (t["nodes"].is_number())
      std::printf("tree size:     %ld nodes so far, about %.3g in all (estimated from %ld closed leaves); at this "
                  "rate about %s\n",
                  e.value("tree_nodes", 0L), t["nodes"].get<double>(), t.value("closed_leaves", 0L),
                  format_duration(t["projected_time_s"].get<double>()).c_str());
    else
      std::printf("tree size:     %ld nodes so far; no leaf closed yet, no estimate\n", e.value("tree_nodes", 0L));
  }
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
}  // namespace

Action register_bnb(CLI::App& root) {
  auto args = std::make_shared<BnbArgs>();
  CLI::App* cmd = root.add_subcommand(
      "bnb", "In-house NLP branch-and-bound over the visit order (subset bounds from fixed-order NLPs, or the "
             "non-convex assignment relaxation)");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  add_option_flags(cmd, branch_and_bound_option_table(), args->options);
  cmd->add_option("--out", args->out, "Write the result JSON here (also on a time limit or SIGINT)");
  cmd->add_option("--certificate", args->certificate,
                  "Write what the proof rests on here (subset bound; also on a limit: then with its open nodes), for "
                  "`multigoal check-certificate`");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    const BranchAndBoundOptions& o = args->options;
    o.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    if (!args->certificate.empty()) {
      if (o.bound != BranchAndBoundOptions::Bound::Subset)
        throw InputError("--certificate needs --bound subset (a local solve of the relaxation proves nothing)");
      if (o.restriction_size > 0)
        throw InputError("--certificate cannot nest the restricted tree's proof yet: drop --restriction-size");
      check_output_file(args->certificate);
    }
    std::function<void(const std::string&)> log;
    if (!args->quiet) log = [](const std::string& line) { std::cerr << "[bnb] " << line << std::endl; };
    TreeCertificate certificate;
    const Result r = run_branch_and_bound(instance, o, log, StopToken::signals(),
                                          args->certificate.empty() ? nullptr : &certificate);
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->certificate.empty()) write_json_file_or_rescue(args->certificate, certificate_to_json(certificate));
    if (!args->quiet) print_summary(r);
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
