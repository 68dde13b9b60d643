#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "base/file_write.hpp"
#include "base/number_format.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "minlp/branch_and_bound.hpp"
#include "minlp/tree_on_slurm.hpp"

namespace multigoal::cli {

namespace {
struct BnbArgs {
  std::string instance_path, out, certificate, options_file;
  std::vector<std::string> subtrees;
  BranchAndBoundOptions options;
  bool quiet = false;
  // bnb slurm
  std::string slurm_instance;
  BranchAndBoundOptions slurm_tree;
  TreeOnSlurmOptions slurm;
  // bnb merge
  std::string merge_dir;
};

int run_merge(const BnbArgs& a) {
  const TreeDirMerge m = merge_tree_dir(a.merge_dir);
  const TreeCertificate& c = m.merge.certificate;
  const nlohmann::json& t = m.summary["tree"];
  long merged = 0;
  for (const auto& p : m.summary["parts"]) merged += p["state"] == "merged";
  std::printf("instance:      %s (%zu waypoints)\n", c.instance.name.c_str(), c.instance.waypoints.size());
  std::printf("parts:         %ld merged of %zu", merged, m.summary["parts"].size());
  if (!m.merge.missing_parts.empty()) {
    std::string missing;
    for (int i : m.merge.missing_parts) missing += (missing.empty() ? "" : " ") + std::to_string(i);
    std::printf("; missing (no certificate: see logs/part-I.log): %s", missing.c_str());
  }
  std::printf("\n");
  if (c.incumbent_order.empty()) std::printf("incumbent:     none\n");
  else std::printf("incumbent:     %.6f, order %s\n", c.incumbent_energy, format_order(c.incumbent_order).c_str());
  if (m.merge.proven) {
    std::printf("proven:        yes, every leaf closed (gap at most the prune tolerance %s)\n",
                format_number(c.prune_tolerance, 3).c_str());
  } else {
    const std::string gap = std::isfinite(m.merge.gap) ? format_percent(m.merge.gap)
                            : c.incumbent_order.empty()  ? "none (no incumbent)"
                                                         : "none (an open leaf has no bound yet)";
    std::printf("proven:        no; lower bound %s, gap %s; %ld open leaves (", format_value(c.lower_bound).c_str(),
                gap.c_str(), m.summary["leaves"].value("open", 0L));
    bool first = true;
    for (std::size_t i = 0; i < m.merge.open_leaves_by_part.size(); ++i)
      if (m.merge.open_leaves_by_part[i] > 0)
        std::printf("%spart %zu: %d", first ? "" : ", ", i, m.merge.open_leaves_by_part[i]), first = false;
    if (m.merge.open_leaves_ramp_up > 0) std::printf("%sramp-up: %d", first ? "" : ", ", m.merge.open_leaves_ramp_up);
    std::printf(")\n");
  }
  std::printf("tree:          %s closed (tree weight), %ld nodes so far, %.3f CPU hours",
              format_percent(t.value("covered", 0.0)).c_str(), t.value("nodes_so_far", 0L),
              t.value("cpu_time_s", 0.0) / 3600);
  if (!m.merge.proven && t["projected_cpu_time_s"].is_number())
    std::printf("; about %.3g nodes and %s of CPU in all (a low estimate while the open part is the deep one)",
                t["projected_nodes"].get<double>(), format_duration(t["projected_cpu_time_s"].get<double>()).c_str());
  std::printf("\n");
  std::printf("certificate:   %s (multigoal check-certificate re-derives it)\n", m.certificate_path.c_str());
  std::printf("summary:       %s\n", m.summary_path.c_str());
  return m.merge.proven ? kExitSolved : kExitNoSolution;
}

int run_slurm(BnbArgs& a) {
  const Instance instance = load_instance(a.slurm_instance);
  a.slurm.binary = own_executable();
  const TreeOnSlurmOutcome out = run_tree_on_slurm(instance, a.slurm_tree, a.slurm, [](const std::string& line) {
    std::cerr << "[bnb slurm] " << line << std::endl;
  });
  std::printf("%s\n", out.dir.c_str());
  if (out.merge_exit_code >= 0) {
    BnbArgs m;
    m.merge_dir = out.dir;
    run_merge(m);
    return out.merge_exit_code;
  }
  return kExitSolved;
}

void print_bnb_summary(const Result& r) {
  const auto* report = report_as<TreeSearchReport>(r);
  if (report == nullptr || !report->bnb) throw std::logic_error("bnb: a result without its tree's report");
  const BnbTreeRecord& tree = *report->bnb;
  std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
  const bool subset = report->subset_bound;
  std::printf("search:        %s%s\n", r.search ? to_string(*r.search) : "-",
              r.search != SearchOutcome::Complete ? ""
              : subset ? " (tree exhausted: optimal as far as each fixed-order NLP reached its global optimum)"
                       : " (tree exhausted; relaxations solved locally: pseudo-optimal)");
  std::printf("status:        %s (the solve of its order)\n", to_string(r.status));
  if (has_solution(r.status)) {
    std::printf("order:         %s\n", format_order(r.order).c_str());
    std::printf("energy:        %.6f N^2 m^2 s (found at %.1f s)\n", r.energy, report->time_to_incumbent_s);
  } else {
    std::printf("energy:        none (no incumbent)\n");
  }
  if (tree.shared_incumbent)
    std::printf("shared:        %.6f from the incumbent file (another search's order, lower than this one's own: "
                "the bound and gap are against it)\n",
                tree.shared_incumbent->energy);
  if (tree.options.contains("subtrees"))
    std::printf("subtrees:      %zu (only the orders beginning with one of them)\n", tree.options["subtrees"].size());
  if (subset)
    std::printf("best bound:    %s (subset bound; root %s); gap %s\n", format_value(report->best_bound).c_str(),
                format_value(tree.root_bound).c_str(), format_gap(report->gap).c_str());
  else
    std::printf("best bound:    %s (relaxation value, not a certificate); gap %s\n",
                format_value(report->best_bound).c_str(), format_gap(report->gap).c_str());
  std::printf("nodes:         %ld processed, %ld open, %ld pruned, %ld relaxation failures\n",
              report->nodes.value_or(0L), tree.open_nodes, tree.pruned_nodes, tree.relaxation_failures);
  std::printf("NLP solves:    %d (%ld distinct orders)\n", r.nlp_solves, tree.orders_solved);
  if (r.search != SearchOutcome::Complete) {
    const TreeEstimate& t = tree.estimate;
    if (std::isfinite(t.nodes))
      std::printf("tree size:     %ld nodes so far, about %.3g in all (estimated from %ld closed leaves); at this "
                  "rate about %s\n",
                  tree.tree_nodes, t.nodes, t.closed_leaves, format_duration(t.projected_time_s).c_str());
    else
      std::printf("tree size:     %ld nodes so far; no leaf closed yet, no estimate\n", tree.tree_nodes);
  }
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
}  // namespace

Action register_bnb(CLI::App& root) {
  auto args = std::make_shared<BnbArgs>();
  CLI::App* cmd = root.add_subcommand(
      "bnb", "In-house NLP branch-and-bound over the visit order (subset bounds from fixed-order NLPs, or the "
             "non-convex assignment relaxation)");
  cmd->add_option("instance", args->instance_path, "Instance JSON file");
  add_option_flags(cmd, branch_and_bound_option_table(), args->options);
  cmd->add_option("--subtree", args->subtrees,
                  "Search only the orders beginning with this prefix of waypoint ids (e.g. 3,1,4); repeatable, "
                  "none extending another")
      ->allow_extra_args(false);
  cmd->add_option("--options", args->options_file,
                  "Every tree option from this JSON file (as a result's \"options\" or bnb slurm's options.json), "
                  "instead of their flags");
  cmd->add_option("--out", args->out, "Write the result JSON here (also on a time limit or SIGINT)");
  cmd->add_option("--certificate", args->certificate,
                  "Write what the proof rests on here (subset bound; also on a limit: then with its open nodes), for "
                  "`multigoal check-certificate`");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  CLI::App* slurm = cmd->add_subcommand(
      "slurm", "Split the tree into parts by a ramp-up run here, write them as a Slurm job array with a dependent "
               "merge into --out (--time-limit and --jobs are each part's); --submit runs sbatch, --wait returns "
               "when the merge has ended, with its exit code (0: proven, 3: open parts left)");
  slurm->add_option("instance", args->slurm_instance, "Instance JSON file")->required();
  slurm->add_option("--out", args->slurm.out_dir, "An empty or new folder for the parts, scripts, logs and the merge")
      ->required();
  add_option_flags(slurm, tree_on_slurm_option_table(), args->slurm);
  add_option_flags(slurm, branch_and_bound_option_table(), args->slurm_tree);

  CLI::App* merge = cmd->add_subcommand(
      "merge", "Merge the parts of a bnb slurm folder into one certificate (DIR/certificate.json) and say whether "
               "it proves the incumbent; exit 0 proven, 3 open parts left");
  merge->add_option("dir", args->merge_dir, "The folder bnb slurm wrote")->required();

  return [args, cmd, slurm, merge]() {
    if (merge->parsed()) return run_merge(*args);
    if (slurm->parsed()) return run_slurm(*args);
    if (args->instance_path.empty()) throw InputError("bnb: an instance file is required");
    const Instance instance = load_instance(args->instance_path);
    BranchAndBoundOptions& o = args->options;
    if (!args->options_file.empty()) {
      // The file holds every option: a flag beside it would be overridden unseen.
      for (const auto& e : branch_and_bound_option_table().entries())
        if (!e.spec.flag.empty() && cmd->count(e.spec.first_flag()) > 0)
          throw InputError("--options " + args->options_file + " holds the tree options: drop " +
                           e.spec.first_flag());
      const nlohmann::json j = read_json_file(args->options_file, "options file");
      try {
        o = BranchAndBoundOptions{};
        branch_and_bound_option_table().from_json(o, j);
      } catch (const InputError& e) {
        throw InputError("--options " + args->options_file + ": " + e.what());
      }
    }
    for (const std::string& text : args->subtrees) o.subtrees.push_back(parse_ids(text, "--subtree", "3,1,4"));
    o.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    if (!args->certificate.empty()) {
      if (o.bound != BranchAndBoundOptions::Bound::Subset)
        throw InputError("--certificate needs --bound subset (a local solve of the relaxation proves nothing)");
      check_output_file(args->certificate);
    }
    std::function<void(const std::string&)> log;
    if (!args->quiet) log = [](const std::string& line) { std::cerr << "[bnb] " << line << std::endl; };
    TreeCertificate certificate;
    const Result r = run_branch_and_bound(instance, o, log, StopToken::signals(),
                                          args->certificate.empty() ? nullptr : &certificate);
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->certificate.empty()) write_json_file_or_rescue(args->certificate, certificate_to_json(certificate));
    if (!args->quiet) print_bnb_summary(r);
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
