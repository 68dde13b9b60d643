#pragma once
// `bench merge A.db B.db ... --db ALL.db`: the shard histories of one sweep (bench --shard
// I/N, one file each, e.g. the tasks of a Slurm array) made into one run of the suite in
// ALL.db, each task exactly once, so that `report --db ALL.db` reads it as any run.
//
// - From each file, the latest run of each shard it holds is taken.
// - Refused as a whole, with ALL.db untouched (InputError): runs of different suites
//   (name or hash), commits, shard counts or batches; one shard twice; a task key twice.
// - Refused by name, the others merged: a file that is missing, not a history, corrupt,
//   or holds no bench run. The merged run is then incomplete.
// - The merged run is "complete" when every shard 0..N-1 is there and complete, else
//   "interrupted"; merging the same batch again (after the missing shards ran, or were
//   resumed) replaces that run's tasks in one transaction, so it never holds a task twice.
//   Shards without a batch name make a new run each merge.
// - Each task keeps the node it ran on; the run's machine lists every node.

#include <cstdint>
#include <string>
#include <vector>

namespace multigoal {

struct MergeOutcome {
  std::int64_t run_id = 0;            // in the merged history
  std::string suite, batch;
  int shard_count = 0;
  std::vector<int> shards_merged;     // shard indices found, ascending
  std::vector<int> shards_missing;    // of 0..N-1
  std::vector<int> shards_unfinished; // found, but their run is not complete
  std::vector<std::string> refused;   // "FILE: why", files left out
  int tasks = 0;                      // rows in the merged run
  bool replaced = false;              // an earlier merge of the batch was replaced
  bool complete() const { return refused.empty() && shards_missing.empty() && shards_unfinished.empty(); }
};

MergeOutcome merge_shards(const std::vector<std::string>& shard_files, const std::string& db_path);

}  // namespace multigoal
