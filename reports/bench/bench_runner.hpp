#pragma once
// `multigoal bench`: runs the tasks of a suite, each as a child process of the multigoal
// executable,
//   multigoal COMMAND... INSTANCE --time-limit T [--seed S] --out RESULT
// and records each in the history (bench_history.hpp) in its own transaction when the
// child ends: status, energy, order, times and NLP solves from the result file; a child
// that leaves no result (unknown subcommand, refused input, crash) is a "failed" row with
// its exit code and the tail of its stderr.
//
// - jobs children run at once; the parent alone writes the database.
// - A child still running kill_grace_s after its time limit gets SIGTERM (it writes its
//   best result, which is recorded), and SIGKILL kill_grace_s later ("failed").
// - the signal stop token (SIGINT/SIGTERM, run_control.hpp) stops handing out tasks, forwards SIGTERM to
//   the running children and records nothing from them: their results are cut short,
//   and --resume runs them again. The run stays "interrupted".
// - Children get SIGTERM when the runner dies (PR_SET_PDEATHSIG), so a runner killed
//   with SIGKILL leaves no orphan solving on.
// - resume: continue the latest run of the suite (and shard) that is not complete,
//   running only the task keys it does not have; refused when the suite (or one of its
//   instances) changed since (its hash differs), or the commit did. Without such a run
//   a new one starts.
//   With a batch, the run to continue is the latest of that batch and shard; when it is
//   complete there is nothing to do (a resubmitted array task that had finished).
// - shard: only the tasks of that shard (bench_shard.hpp), in a run marked with it.
// - A task whose first run took less than short_task_s is run time_repeats times in
//   all; the row keeps the first run's result, the median time and every sample, so a
//   comparison of two runs can tell a slower build from a noisy machine.

#include <cstdint>
#include <functional>
#include <string>

#include "base/option_table.hpp"
#include "reports/bench/bench_history.hpp"
#include "reports/bench/bench_shard.hpp"
#include "reports/bench/bench_suite.hpp"

namespace multigoal {

struct BenchOptions {
  std::string db_path;
  std::string binary;           // the multigoal executable to run tasks with
  int jobs = 1;
  bool resume = false;
  std::string results_dir;      // keep each result as DIR/run-ID/TASK.json; empty: keep none
  bool results_per_run = true;  // false: DIR/TASK.json (`paper`: DIR is the report's, one run's)
  double kill_grace_s = 10.0;
  ShardSpec shard;              // default: the whole suite
  std::string batch;            // names the shards of one sweep (bench slurm sets it)
  int time_repeats = 3;         // runs of a short task in all, for its median time
  double short_task_s = 2.0;    // a task is short when its first run took less
  // jobs counts cores, not tasks: a task takes as many as its command's --jobs (1 without),
  // and single-core tasks run side by side while a task of all the cores runs alone
  // (`paper`, whose tasks use --jobs workers each).
  bool jobs_are_cores = false;

  void validate() const;        // throws InputError naming the option
};
// The run's options (jobs, resume, shard, batch, kill grace, timing repeats); db_path,
// binary and the results folder are the caller's inputs, not in the table.
const OptionTable<BenchOptions>& bench_option_table();

struct BenchOutcome {
  std::int64_t run_id = 0;
  int total = 0;                // tasks of the suite (of the shard)
  int recorded_before = 0;      // already in the run when this call began (resume)
  int recorded = 0;             // recorded by this call
  int failed = 0;               // of those, rows with status "failed"
  bool interrupted = false;
  double elapsed_s = 0.0;
};

using BenchProgress = std::function<void(const std::string& line)>;

// The cores a task of `method` takes when jobs are cores: its --jobs value (0: all), at
// least 1, at most `cores` (a task wanting more runs alone).
int task_cores(const SuiteMethod& method, int cores);
// Which waiting task to start with `free` cores left: the first in the list that fits
// (later single-core tasks fill in beside a running one), or the first of all when
// nothing runs; -1 when none may start now. `waiting`: the cores of each task still to
// start, in suite order; `running`: how many tasks run.
int next_task_to_start(const std::vector<int>& waiting, int free, int running);

// Opens (or creates) the history first, so an unwritable --db is refused before any
// task. Throws InputError on bad options.
BenchOutcome run_bench(const BenchSuite& suite, const BenchOptions& options, const BenchProgress& progress = {});

// The commit being measured: the one this binary was built from (build_info.hpp), so
// that it is known wherever the binary runs, not only inside the checkout.
std::string describe_commit();

}  // namespace multigoal
