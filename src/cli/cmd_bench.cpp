#include <unistd.h>

#include <climits>
#include <cstdio>
#include <iostream>
#include <memory>

#include "bench_runner.hpp"
#include "commands.hpp"

namespace multigoal::cli {

namespace {

struct BenchArgs {
  std::string suite, suite_dir = "instances/suites";
  BenchOptions options;
  bool list = false;
};

// This very executable, so that the tasks run the build being measured.
std::string own_executable() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("bench: cannot find the multigoal executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

}  // namespace

Action register_bench(CLI::App& root) {
  auto args = std::make_shared<BenchArgs>();
  BenchOptions& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "bench",
      "Run a benchmark suite, one child process per task, each finished task one row in a SQLite history. "
      "Exit 0: every task recorded (failed tasks are rows too); 3: interrupted, --resume continues");
  cmd->add_option("--suite", args->suite, "Suite name (SUITE_DIR/NAME.json) or suite file")->required();
  cmd->add_option("--db", o.db_path, "SQLite history file (created if needed)");
  cmd->add_option("--suite-dir", args->suite_dir, "Where suite names are looked up")->capture_default_str();
  cmd->add_option("--jobs", o.jobs, "Tasks run at once")->capture_default_str();
  cmd->add_flag("--resume", o.resume, "Continue the latest unfinished run of the suite: only its missing tasks");
  cmd->add_option("--results-dir", o.results_dir, "Keep every result file in DIR/run-ID/ (default: none kept)");
  cmd->add_option("--kill-grace", o.kill_grace_s,
                  "Seconds past a task's time limit before SIGTERM, and again before SIGKILL")
      ->capture_default_str();
  cmd->add_flag("--list", args->list, "Print the suite's tasks and exit (no --db needed)");

  return [args]() {
    const BenchSuite suite = load_suite(resolve_suite_path(args->suite, args->suite_dir));
    if (args->list) {
      for (const auto& t : suite.tasks) std::printf("%s\n", t.key.c_str());
      std::printf("suite %s (hash %s): %zu instances, %zu methods, %zu tasks\n", suite.name.c_str(),
                  suite.hash.c_str(), suite.instances.size(), suite.methods.size(), suite.tasks.size());
      return kExitSolved;
    }
    if (args->options.db_path.empty()) throw InputError("--db is required (unless --list)");
    args->options.binary = own_executable();
    const BenchOutcome out = run_bench(suite, args->options, [](const std::string& line) {
      std::cerr << "[bench] " << line << std::endl;
    });
    std::printf("run %lld of suite %s: %d of %d tasks recorded (%d before, %d now, %d failed) in %.0f s; %s%s\n",
                static_cast<long long>(out.run_id), suite.name.c_str(), out.recorded_before + out.recorded, out.total,
                out.recorded_before, out.recorded, out.failed, out.elapsed_s, args->options.db_path.c_str(),
                out.interrupted ? " (interrupted: run again with --resume)" : "");
    return out.interrupted ? kExitNoSolution : kExitSolved;
  };
}

}  // namespace multigoal::cli
