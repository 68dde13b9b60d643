#pragma once
// The benchmark history: one SQLite file holding every bench run and every finished task.
// Schema version 2 (version 1, without shards, batches, nodes, CPU times, peak memory and
// time samples, is
// upgraded in place when opened).
//
// A task row is inserted in its own transaction when the task ends, so a bench killed at
// any moment (SIGKILL included) keeps every finished task and nothing half-done;
// UNIQUE(run_id, task_key) makes a second row for a task impossible. Journal: WAL with
// synchronous=FULL. WAL lets `report --db` read a consistent snapshot while a nightly
// bench is writing, without either waiting on the other; FULL syncs the log at every
// commit, so a finished task survives even a power cut. Commits are one per task
// (seconds apart), so the syncs cost nothing measurable. A process being killed never
// loses a committed transaction in either journal mode.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

struct sqlite3;

namespace multigoal {

struct RunRecord {
  std::int64_t id = 0;
  std::string suite, suite_file, suite_hash;
  std::string commit;      // see describe_commit (bench_runner.hpp)
  std::string binary;      // the multigoal executable the tasks ran
  std::string machine;     // host name
  std::string cpu;         // model name from /proc/cpuinfo, or empty
  int cores = 0;           // online processors
  int jobs = 1;            // tasks run at once
  std::string started_at;  // ISO 8601 UTC
  std::string ended_at;    // empty until every task was recorded
  std::string state;       // "running", "interrupted" (resumable), "complete"
  int tasks_total = 0;     // of this run: the suite's, or its shard's
  int shard_index = 0;     // bench --shard I/N: I and N; 0/1 for a whole suite
  int shard_count = 1;
  std::string batch;       // bench --batch: names the shards of one sweep; empty: none
  int merged_shards = 0;   // a run made by `bench merge` from this many shards; 0: ran here
  int tasks_recorded = 0;  // filled in by runs(); ignored by begin_run
};

struct TaskRecord {
  std::int64_t run_id = 0;
  std::string key, instance, method;
  std::optional<std::uint64_t> seed;
  std::string command;                // the child's arguments after the program, as a JSON array
  std::string status;                 // status_label of the result, or "failed" (no result)
  std::optional<double> energy;       // when the status carries a solution
  std::vector<int> order;
  std::optional<double> wall_time_s;  // the method's own wall time (result file)
  double process_time_s = 0.0;        // the child process, start to exit
  // User + system time of the child and its waited-for descendants (the median over
  // repeats): unlike wall time, hardly moved by other load on the machine.
  std::optional<double> cpu_time_s;
  std::optional<double> max_rss_mb;   // the child's peak resident memory (the largest repeat), MiB
  int nlp_solves = 0;
  int exit_code = 0;                  // the child's; 128 + N when killed by signal N
  std::string started_at, ended_at;   // ISO 8601 UTC
  std::string error;                  // why there is no result, or what the runner did (timeout)
  std::string result_json;            // the result without its trajectory samples; empty: none
  std::string node;                   // host the task ran on (a merged run has several)
  // The method's time of every repeat of a short task (bench --time-repeats), first run
  // first; wall_time_s is their median. Empty: run once.
  std::vector<double> time_samples;
};

// The moment as "2026-11-01T12:34:56Z".
std::string utc_now();

class BenchHistory {
 public:
  // create: open or create `path` for a bench run; the schema is made and a write is
  // tried at once, so a path that cannot be written is refused here, before any task.
  // !create: open an existing history to read (report). Throws InputError naming --db.
  BenchHistory(const std::string& path, bool create);
  ~BenchHistory();
  BenchHistory(const BenchHistory&) = delete;
  BenchHistory& operator=(const BenchHistory&) = delete;

  std::int64_t begin_run(const RunRecord& run);  // returns the new run's id
  void set_run_state(std::int64_t run_id, const std::string& state, const std::string& ended_at);
  // One transaction. Throws std::runtime_error when the task is already recorded.
  void record_task(const TaskRecord& task);

  // The latest run of `suite` that is not complete; with a shard given, of that shard.
  std::optional<RunRecord> last_unfinished_run(const std::string& suite, int shard_index = 0,
                                               int shard_count = 1) const;
  // The latest run of `suite`, shard and batch, in any state (batch must not be empty).
  std::optional<RunRecord> latest_batch_run(const std::string& suite, int shard_index, int shard_count,
                                            const std::string& batch) const;
  // Runs oldest first; every suite when `suite` is empty.
  std::vector<RunRecord> runs(const std::string& suite = {}) const;
  std::vector<TaskRecord> tasks(std::int64_t run_id) const;
  std::set<std::string> task_keys(std::int64_t run_id) const;

  // The run `bench merge` made of `batch` (not empty) of `suite`, if any.
  std::optional<RunRecord> merged_batch_run(const std::string& suite, const std::string& batch) const;
  // For `bench merge`: one transaction that replaces the tasks of run `run_id` by `tasks`
  // and sets its state, or adds a new run when run_id is 0. Returns the run's id.
  std::int64_t store_merged_run(RunRecord run, const std::vector<TaskRecord>& tasks);

  // bench prune: removes every run of `suite` (of every suite when empty) but its newest
  // `keep` (>= 1), with their tasks, in one transaction, then compacts the file (VACUUM).
  // A run in state "running" stays whatever its age: a bench may be writing to it.
  // Returns the ids removed, oldest first.
  std::vector<std::int64_t> prune_runs(const std::string& suite, int keep);

 private:
  void exec(const char* sql) const;
  void insert_task(const TaskRecord& task);  // inside a transaction
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace multigoal
