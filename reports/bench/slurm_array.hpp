#pragma once
// `bench slurm --suite NAME --out DIR`: a suite as a Slurm job array, in the manner of
// SCIP's `make testcluster`: one array task per shard (bench --shard I/N), each with hard
// time and memory limits, and the merge (bench_merge.hpp) as a job that depends on the
// whole array (afterany: it runs even when shards failed, were cancelled or timed out, and
// says which are missing).
//
// DIR gets:
//   batch.json      what the sweep is: batch name, suite and its hash, shards, limits
//   shards.sbatch   the array; `sbatch --array=I DIR/shards.sbatch` reruns shard I alone,
//                   resuming it (bench --resume --batch): finished tasks are not run again,
//                   a finished shard exits at once
//   merge.sbatch    merges DIR/shards/shard-*.db into DIR/history.db, writes its exit code
//                   to DIR/merge.exit
//   shards/ logs/   the shard histories, the jobs' output
// Writing into a DIR that holds a sweep of the same suite and shard count keeps its batch
// name, so submitting again resumes that sweep; a DIR of another suite is refused.
//
// Time per array task: its shard's tasks' time limits, each plus twice the kill grace
// (the runner's SIGTERM and SIGKILL), the short tasks' timing repeats, divided over the
// shard's jobs but never below its longest task; times time_margin plus startup_s.
// Memory per array task: mem_per_task_mb for each of its jobs.

#include <functional>
#include <string>

#include "base/option_table.hpp"
#include "reports/bench/bench_suite.hpp"
#include "run/slurm_jobs.hpp"  // slurm_time

namespace multigoal {

struct SlurmArrayOptions {
  std::string out_dir;
  std::string binary;             // the multigoal executable (absolute)
  int shards = 0;                 // 0: one per task, at most 64
  int array_limit = 0;            // array tasks running at once (%L); 0: Slurm decides
  std::string partition;          // empty: the cluster's default
  bool exclusive = false;         // a node per array task
  int jobs = 1;                   // bench --jobs in each array task (= --cpus-per-task)
  double kill_grace_s = 10.0;
  int time_repeats = 3;
  double short_task_s = 2.0;
  double time_margin = 1.25;
  double startup_s = 120.0;
  int mem_per_task_mb = 1024;     // measured peaks: 78 MiB (heuristic, 100 waypoints), 34 MiB (Bonmin, 18)
  bool submit = false;
  bool wait = false;              // with submit: until the merge job has ended
  double poll_s = 2.0;

  void validate() const;          // throws InputError naming the option
};
// The array's options; out_dir and binary are the caller's inputs, not in the table. The
// kill grace and the timing repeats are bench's own (bench_option_table()).
const OptionTable<SlurmArrayOptions>& slurm_array_option_table();

struct SlurmArrayOutcome {
  std::string batch, dir;
  int shards = 0;
  double time_limit_s = 0.0;      // per array task, as written
  int mem_mb = 0;
  std::string array_job, merge_job;  // job ids, when submitted
  int merge_exit_code = -1;       // with wait: the merge's exit code
};

using SlurmProgress = std::function<void(const std::string& line)>;

SlurmArrayOutcome write_slurm_array(const BenchSuite& suite, const SlurmArrayOptions& options,
                                    const SlurmProgress& progress = {});

}  // namespace multigoal
