#include <unistd.h>

#include <climits>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "reports/bench/bench_merge.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/bench/bench_suite.hpp"
#include "reports/bench/slurm_array.hpp"
#include "reports/history_report.hpp"

namespace multigoal::cli {

namespace {

struct BenchArgs {
  std::string suite, suite_dir = MULTIGOAL_SOURCE_INSTANCES_DIR "/suites";
  BenchOptions options;
  bool list = false;
  // bench merge
  std::vector<std::string> shard_files;
  std::string merged_db;
  // bench slurm
  std::string slurm_suite;
  SlurmArrayOptions slurm;
  // bench compare
  std::string compare_base, compare_run = "latest", compare_db, compare_base_db, compare_suite, compare_out;
  bool fail_on_regression = false;
  HistoryThresholds thresholds;
  // bench init
  std::string init_file;
  std::vector<std::string> init_instances;
  // bench prune
  std::string prune_db, prune_suite;
  int prune_keep = 0;
};

std::string listed(const std::vector<int>& v) {
  std::string s;
  for (int i : v) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

int run_merge(const BenchArgs& a) {
  const MergeOutcome m = merge_shards(a.shard_files, a.merged_db);
  for (const std::string& r : m.refused) std::cerr << "[bench merge] refused " << r << '\n';
  std::printf("run %lld of suite %s%s in %s: %d tasks from %zu of %d shards%s%s%s; %s\n",
              static_cast<long long>(m.run_id), m.suite.c_str(),
              m.batch.empty() ? "" : (" (batch " + m.batch + ")").c_str(), a.merged_db.c_str(), m.tasks,
              m.shards_merged.size(), m.shard_count,
              m.shards_missing.empty() ? "" : ("; missing shards " + listed(m.shards_missing)).c_str(),
              m.shards_unfinished.empty() ? "" : ("; unfinished shards " + listed(m.shards_unfinished)).c_str(),
              m.replaced ? "; replaced the earlier merge of the batch" : "",
              m.complete() ? "complete" : "incomplete (rerun the missing or unfinished shards, then merge again)");
  return m.complete() ? kExitSolved : kExitNoSolution;
}

int run_compare(BenchArgs& a) {
  a.thresholds.validate();
  if (!a.compare_out.empty()) check_output_dir(a.compare_out);
  const BenchHistory history(a.compare_db, false);
  const RunRecord latest = select_run(history, a.compare_run, a.compare_suite, "RUN");
  std::optional<BenchHistory> other;
  if (!a.compare_base_db.empty()) other.emplace(a.compare_base_db, false);
  const BenchHistory& base_history = other ? *other : history;
  const RunRecord base = select_run(base_history, a.compare_base, latest.suite, "BASE");
  const HistoryData d = compare_runs(base_history, base, history, latest, a.thresholds);
  std::cout << "compare: suite " << d.suite << ", run " << latest.id << " (" << latest.started_at << ", "
            << latest.commit.substr(0, 12) << ") against run " << base.id << " (" << base.started_at << ", "
            << base.commit.substr(0, 12) << (other ? ", " + a.compare_base_db : "") << ")\n"
            << comparison_summary(d, "compare: ");
  if (!a.compare_out.empty()) {
    ReportOptions options;
    options.title = "multigoal bench compare: suite " + d.suite;
    options.sections.push_back(history_section(d));
    const ReportSummary s = write_sections_report(a.compare_out, options);
    std::cout << "compare: " << s.html_path << ", " << s.markdown_path << '\n';
  }
  return a.fail_on_regression && d.regressions > 0 ? kExitNoSolution : kExitSolved;
}

// A starter suite: the given instance files (or two generated ones), the default heuristic
// with two seeds against two ordering baselines. Checked by the suite reader before it is
// written; an existing file is never replaced.
int run_init(const BenchArgs& a) {
  namespace fs = std::filesystem;
  if (fs::exists(fs::symlink_status(a.init_file)))
    throw InputError("bench init: '" + a.init_file + "' exists (give a new file name, or remove it)");
  check_output_file(a.init_file);
  const fs::path folder = fs::absolute(a.init_file).parent_path();
  nlohmann::ordered_json instances = nlohmann::ordered_json::array();
  for (const std::string& file : a.init_instances) {
    check_input_file(file, "bench init: instance");
    // Relative when the instance lies under the suite's folder (the two move together), else absolute.
    const fs::path relative = fs::absolute(file).lexically_normal().lexically_relative(folder);
    const bool under = !relative.empty() && *relative.begin() != "..";
    instances.push_back({{"group", "mine"}, {"file", under ? relative.string() : fs::absolute(file).lexically_normal().string()}});
  }
  if (instances.empty())
    instances.push_back({{"group", "mine"},
                         {"generate", {{"family", "random"}, {"points", 10}, {"min_spacing", 0.1}}},
                         {"seeds", {1, 2}}});
  const std::string name = fs::path(a.init_file).stem().string();
  const nlohmann::ordered_json suite = {
      {"name", name},
      {"description", "Made by multigoal bench init: the default heuristic against two ordering baselines."},
      {"time_limit_s", 120},
      {"instances", instances},
      {"methods",
       {{{"name", "heuristic"}, {"command", {"heuristic", "--jobs", "1"}}, {"seeds", {1, 2}}},
        {{"name", "nearest"}, {"command", {"baseline", "--method", "nearest"}}},
        {{"name", "min-turn"}, {"command", {"baseline", "--method", "min-turn"}}}}}};
  const std::string text = suite.dump(2) + "\n";
  const BenchSuite checked = suite_from_json(nlohmann::json::parse(text), folder.string(), text);
  write_file_atomically(a.init_file, text);
  std::printf("%s: suite '%s', %zu instances, %zu methods, %zu tasks; run it with: multigoal bench --suite %s --db "
              "HISTORY.db\n",
              a.init_file.c_str(), checked.name.c_str(), checked.instances.size(), checked.methods.size(),
              checked.tasks.size(), a.init_file.c_str());
  return kExitSolved;
}

int run_prune(const BenchArgs& a) {
  BenchHistory history(a.prune_db, false);
  if (!a.prune_suite.empty() && history.runs(a.prune_suite).empty()) {
    std::string known;
    for (const auto& r : history.runs())
      if (known.find("'" + r.suite + "'") == std::string::npos) known += (known.empty() ? "" : ", ") + ("'" + r.suite + "'");
    throw InputError("--suite: no run of suite '" + a.prune_suite + "' in " + a.prune_db + " (it has: " +
                     (known.empty() ? "no runs" : known) + ")");
  }
  const std::vector<std::int64_t> removed = history.prune_runs(a.prune_suite, a.prune_keep);
  std::string ids;
  for (std::int64_t id : removed) ids += (ids.empty() ? "" : " ") + std::to_string(id);
  std::printf("%s: removed %zu run%s%s%s, kept the newest %d of %s\n", a.prune_db.c_str(), removed.size(),
              removed.size() == 1 ? "" : "s", removed.empty() ? "" : " (", removed.empty() ? "" : (ids + ")").c_str(),
              a.prune_keep, a.prune_suite.empty() ? "each suite" : ("suite " + a.prune_suite).c_str());
  return kExitSolved;
}

}  // namespace

Action register_bench(CLI::App& root) {
  auto args = std::make_shared<BenchArgs>();
  BenchOptions& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "bench",
      "Run a benchmark suite, one child process per task, each finished task one row in a SQLite history. "
      "Exit 0: every task recorded (failed tasks are rows too); 3: interrupted, --resume continues");
  cmd->add_option("--suite", args->suite, "Suite name (SUITE_DIR/NAME.json) or suite file");
  cmd->add_option("--db", o.db_path, "SQLite history file (created if needed)");
  cmd->add_option("--suite-dir", args->suite_dir, "Where suite names are looked up")->capture_default_str();
  cmd->add_option("--results-dir", o.results_dir, "Keep every result file in DIR/run-ID/ (default: none kept)");
  add_option_flags(cmd, bench_option_table(), o);
  cmd->add_flag("--list", args->list, "Print the suite's tasks (of --shard, if given) and exit (no --db needed)");

  CLI::App* merge = cmd->add_subcommand(
      "merge", "Merge the shard histories of one sweep into one run in --db. Exit 0: every shard complete; 3: some "
               "shards or files missing or unfinished (merged all the same); 2: shards of different sweeps");
  merge->add_option("shards", args->shard_files, "Shard history files")->required();
  merge->add_option("--db", args->merged_db, "History to merge into (created if needed)")->required();

  CLI::App* slurm = cmd->add_subcommand(
      "slurm", "Write a Slurm job array for a suite (one array task per shard, the merge as a dependent job) "
               "into --out; --submit runs sbatch, --wait returns when the merge has ended, with its exit code");
  SlurmArrayOptions& s = args->slurm;
  slurm->add_option("--suite", args->slurm_suite, "Suite name (SUITE_DIR/NAME.json) or suite file")->required();
  slurm->add_option("--suite-dir", args->suite_dir, "Where suite names are looked up")->capture_default_str();
  slurm->add_option("--out", s.out_dir, "Folder for the scripts, shard histories, logs and history.db")->required();
  add_option_flags(slurm, slurm_array_option_table(), s);

  CLI::App* compare = cmd->add_subcommand(
      "compare",
      "Compare RUN of a history against BASE by the rules of report --db's flags (a run: latest, previous, a run "
      "id, a date YYYY-MM-DD, a commit prefix). Exit 0; 3 with --fail-on-regression when RUN regressed");
  compare->add_option("base", args->compare_base, "The run compared against")->required();
  compare->add_option("run", args->compare_run, "The run compared")->capture_default_str();
  compare->add_option("--db", args->compare_db, "History holding RUN")->required();
  compare->add_option("--base-db", args->compare_base_db,
                      "History holding BASE, when another (e.g. a merged Slurm sweep against a local run)");
  compare->add_option("--suite", args->compare_suite, "The suite whose runs are named (default: RUN's)");
  compare->add_option("--out", args->compare_out, "Also write the comparison to DIR/index.html and DIR/index.md");
  compare->add_flag("--fail-on-regression", args->fail_on_regression, "Exit 3 when RUN regressed against BASE");
  add_option_flags(compare, history_threshold_option_table(), args->thresholds);

  CLI::App* init = cmd->add_subcommand(
      "init", "Write a starter suite FILE: your instance files (none: two generated ones), the default heuristic "
              "against two baselines. An existing FILE is never replaced");
  init->add_option("file", args->init_file, "The suite file to write (its name, without .json, names the suite)")
      ->required();
  init->add_option("instances", args->init_instances, "Instance files (relative to the suite's folder when under it, else absolute)");

  CLI::App* prune = cmd->add_subcommand(
      "prune", "Remove all but the newest --keep runs of each suite (or of --suite) from a history, then compact it");
  prune->add_option("--db", args->prune_db, "The history")->required();
  prune->add_option("--keep", args->prune_keep, "Runs to keep per suite (>= 1)")->required();
  prune->add_option("--suite", args->prune_suite, "Prune this suite only");

  return [args, merge, slurm, compare, init, prune]() -> int {
    if (merge->parsed()) return run_merge(*args);
    if (init->parsed()) return run_init(*args);
    if (prune->parsed()) return run_prune(*args);
    if (compare->parsed()) return run_compare(*args);
    if (slurm->parsed()) {
      const BenchSuite suite = load_suite(resolve_suite_path(args->slurm_suite, args->suite_dir));
      args->slurm.binary = own_executable();
      const SlurmArrayOutcome out = write_slurm_array(suite, args->slurm, [](const std::string& line) {
        std::cerr << "[bench slurm] " << line << std::endl;
      });
      std::printf("%s\n", out.dir.c_str());
      return out.merge_exit_code >= 0 ? out.merge_exit_code : kExitSolved;
    }
    if (args->suite.empty()) throw InputError("bench: --suite is required");
    const BenchSuite suite = load_suite(resolve_suite_path(args->suite, args->suite_dir));
    if (args->list) {
      const std::vector<int> tasks = shard_tasks(suite, args->options.shard);
      for (int t : tasks) std::printf("%s\n", suite.tasks[t].key.c_str());
      std::printf("suite %s (hash %s): %zu instances, %zu methods, %zu tasks%s\n", suite.name.c_str(),
                  suite.hash.c_str(), suite.instances.size(), suite.methods.size(), suite.tasks.size(),
                  args->options.shard.whole()
                      ? ""
                      : ("; shard " + args->options.shard.text() + ": " + std::to_string(tasks.size())).c_str());
      return kExitSolved;
    }
    if (args->options.db_path.empty()) throw InputError("--db is required (unless --list)");
    args->options.binary = own_executable();
    const BenchOutcome out = run_bench(suite, args->options, [](const std::string& line) {
      std::cerr << "[bench] " << line << std::endl;
    });
    std::printf("run %lld of suite %s%s: %d of %d tasks recorded (%d before, %d now, %d failed) in %.0f s; %s%s\n",
                static_cast<long long>(out.run_id), suite.name.c_str(),
                args->options.shard.whole() ? "" : (" shard " + args->options.shard.text()).c_str(),
                out.recorded_before + out.recorded, out.total, out.recorded_before, out.recorded, out.failed,
                out.elapsed_s, args->options.db_path.c_str(),
                out.interrupted ? " (interrupted: run again with --resume)" : "");
    return out.interrupted ? kExitNoSolution : kExitSolved;
  };
}

}  // namespace multigoal::cli
