#include <unistd.h>

#include <climits>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/report.hpp"

namespace multigoal::cli {

namespace {

// What the main job runs is data, instances/suites/paper.json, run by the benchmark
// runner: `paper` only sets the suite's time limits and workers from its flags and
// writes the report over the results.

struct PaperArgs {
  std::string out = "out/paper";
  std::string instances_dir = MULTIGOAL_SOURCE_INSTANCES_DIR;
  std::string suite;  // default: INSTANCES/suites/paper.json
  double time_limit_s = 0.0;        // every method but bnb and bonmin; 0: the suite's
  double minlp_time_limit_s = 0.0;  // bnb and bonmin; 0: the suite's
  int jobs = 0;
  bool no_plots = false;
  bool list = false;
};

// What `paper` changes in the suite; the folders and the output switches are plain flags.
const OptionTable<PaperArgs>& paper_option_table() {
  using namespace option_range;
  using O = PaperArgs;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("time_limit_s", "--time-limit", &O::time_limit_s, above(0),
                  "Wall-clock limit per method and instance [s], except bnb and bonmin",
                  "the suite's (paper.json: 60)")
          .number("minlp_time_limit_s", "--minlp-time-limit", &O::minlp_time_limit_s, above(0),
                  "Wall-clock limit of the branch-and-bound runs (bnb, bonmin) per instance [s]",
                  "the suite's (paper.json: 30)")
          .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Worker processes of each task", "number of cores");
  return table;
}

// The branch-and-bound solvers take --minlp-time-limit, every other method --time-limit,
// as the two flags meant before the experiment was a suite.
bool is_minlp(const SuiteMethod& m) { return m.command.front() == "bnb" || m.command.front() == "bonmin"; }

// The time limits given (not 0) replace the suite's (per method class), and --jobs
// every --jobs value in its commands; the task keys are made again so that the history
// says what ran.
void apply_flags(BenchSuite& suite, const PaperArgs& a) {
  // One task runs at a time and uses the workers (0: every core, in every method).
  const std::string workers = std::to_string(a.jobs);
  for (SuiteMethod& m : suite.methods) {
    if (is_minlp(m) && a.minlp_time_limit_s > 0) m.time_limit_s = a.minlp_time_limit_s;
    if (!is_minlp(m) && a.time_limit_s > 0) m.time_limit_s = a.time_limit_s;
    for (std::size_t k = 0; k + 1 < m.command.size(); ++k)
      if (m.command[k] == "--jobs") m.command[k + 1] = workers;
  }
  for (BenchTask& t : suite.tasks) t.key = task_key(suite.instances[t.instance].name, suite.methods[t.method], t.seed);
}

// The runner's task lines start "DONE/TOTAL": padded to three columns, so that they line
// up as the paper's lines always did.
void say(const std::string& line) {
  const std::size_t slash = line.find('/');
  const bool counted = slash > 0 && slash < 3 && line.find_first_not_of("0123456789") == slash;
  std::fprintf(stderr, "[paper] %*s%s\n", counted ? static_cast<int>(3 - slash) : 0, "", line.c_str());
}

}  // namespace

Action register_paper(CLI::App& root) {
  auto args = std::make_shared<PaperArgs>();
  CLI::App* cmd = root.add_subcommand(
      "paper", "The main job: the suite paper.json (every method on the paper's seven instances) run one task at a "
               "time into OUT/history.db and OUT/results/, then the report over the results");
  cmd->add_option("--out", args->out, "Report folder (results in OUT/results/, the run in OUT/history.db)")
      ->capture_default_str();
  cmd->add_option("--instances", args->instances_dir, "Folder with the paper's instances and suites/paper.json")
      ->capture_default_str();
  cmd->add_option("--suite", args->suite, "Suite file to run (default: INSTANCES/suites/paper.json)");
  add_option_flags(cmd, paper_option_table(), *args);
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw figures");
  cmd->add_flag("--list", args->list, "Print the tasks (with the flags applied) and exit");

  return [args]() {
    namespace fs = std::filesystem;
    paper_option_table().validate(*args);
    const std::string suite_path = args->suite.empty()
                                       ? (fs::path(args->instances_dir) / "suites" / "paper.json").string()
                                       : args->suite;
    BenchSuite suite = load_suite(suite_path);
    apply_flags(suite, *args);
    if (args->list) {
      for (const BenchTask& t : suite.tasks) std::printf("%s\n", t.key.c_str());
      std::printf("suite %s (hash %s): %zu instances, %zu methods, %zu tasks\n", suite.name.c_str(),
                  suite.hash.c_str(), suite.instances.size(), suite.methods.size(), suite.tasks.size());
      return kExitSolved;
    }

    const fs::path results_dir = fs::path(args->out) / "results";
    std::error_code ec;
    fs::create_directories(results_dir, ec);
    if (ec) throw InputError("cannot create '" + results_dir.string() + "': " + ec.message());
    // The report is over OUT/results/: results of an earlier run (another suite, another
    // build) left there would enter it beside this run's. Every run stays in the history.
    for (const auto& e : fs::directory_iterator(results_dir, ec))
      if (e.is_regular_file() && e.path().extension() == ".json") fs::remove(e.path(), ec);

    BenchOptions bo;
    bo.db_path = (fs::path(args->out) / "history.db").string();
    bo.binary = own_executable();
    // The tasks use --jobs workers each: the budget is the cores, so that a task of all of
    // them runs alone and single-core ones (Bonmin, the fixed-order solves) run in pairs.
    bo.jobs = args->jobs > 0 ? args->jobs : std::max(1, static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN)));
    bo.jobs_are_cores = true;
    bo.results_dir = results_dir.string();
    bo.results_per_run = false;
    bo.time_repeats = 1;  // the report shows each method's own time, from one run
    const BenchOutcome run = run_bench(suite, bo, say);
    std::fprintf(stderr, "[paper] run %lld of suite '%s' (hash %s, commit %s) in %s: %d of %d tasks, %d failed\n",
                 static_cast<long long>(run.run_id), suite.name.c_str(), suite.hash.c_str(),
                 describe_commit().c_str(), bo.db_path.c_str(),
                 run.recorded, run.total, run.failed);
    if (run.failed > 0)
      std::fprintf(stderr, "[paper] the failed tasks left no result (their errors are in the lines above and in the "
                           "history); the report has the rest\n");
    if (run.interrupted) std::fprintf(stderr, "[paper] interrupted: reporting what has finished\n");

    bool any = false;  // the report refuses an empty folder
    for (const auto& e : fs::directory_iterator(results_dir, ec)) any = any || e.path().extension() == ".json";
    if (!any) {
      std::fprintf(stderr, "[paper] no task left a result: no report\n");
      return kExitNoSolution;
    }
    ReportOptions ro;
    if (args->no_plots) ro.gnuplot.clear();
    ro.title = suite.name == "paper" ? "multigoal: the paper's seven instances" : "multigoal: suite " + suite.name;
    const ReportSummary s = write_report({results_dir.string()}, args->out, ro);
    for (const auto& k : s.skipped) std::fprintf(stderr, "[paper] skipped %s\n", k.c_str());
    if (!s.figures_note.empty()) std::fprintf(stderr, "[paper] %s\n", s.figures_note.c_str());
    std::printf("report: %s (also %s, %s); %d results, %.0f s\n", s.html_path.c_str(), s.markdown_path.c_str(),
                s.csv_path.c_str(), s.results, run.elapsed_s);
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
