#include "reports/bench/bench_merge.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "model/instance.hpp"
#include "reports/bench/bench_history.hpp"

namespace multigoal {

namespace {

struct ShardRun {
  std::string file;
  RunRecord run;
  std::vector<TaskRecord> tasks;
};

// The latest run of each (suite, shard, batch) in `file`.
std::vector<ShardRun> read_shard_file(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError("no such file");
  const BenchHistory history(file, false);
  std::map<std::tuple<std::string, int, int, std::string>, RunRecord> latest;
  for (const RunRecord& r : history.runs())
    if (r.merged_shards == 0) latest[{r.suite, r.shard_index, r.shard_count, r.batch}] = r;  // runs() is oldest first
  if (latest.empty()) throw InputError("holds no bench run");
  std::vector<ShardRun> out;
  for (const auto& [key, run] : latest) out.push_back({file, run, history.tasks(run.id)});
  return out;
}

std::string joined(const std::set<std::string>& items, const std::string& separator) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : separator) + i;
  return s;
}

// Refuses shards that are not of one sweep, naming the first two files that differ.
void check_one_sweep(const std::vector<ShardRun>& shards) {
  const ShardRun& a = shards.front();
  for (const ShardRun& b : shards) {
    auto refuse = [&](const std::string& what, const std::string& x, const std::string& y) {
      throw InputError("bench merge: shards of different " + what + ": " + a.file + " has " + x + ", " + b.file +
                       " has " + y + " (merge only the shards of one sweep)");
    };
    if (b.run.suite != a.run.suite || b.run.suite_hash != a.run.suite_hash)
      refuse("suites", "'" + a.run.suite + "' (hash " + a.run.suite_hash + ")",
             "'" + b.run.suite + "' (hash " + b.run.suite_hash + ")");
    if (b.run.commit != a.run.commit) refuse("commits", a.run.commit, b.run.commit);
    if (b.run.shard_count != a.run.shard_count)
      refuse("shard counts", std::to_string(a.run.shard_count), std::to_string(b.run.shard_count));
    if (b.run.batch != a.run.batch) refuse("batches", "'" + a.run.batch + "'", "'" + b.run.batch + "'");
  }
  std::map<int, std::string> file_of_shard;
  std::map<std::string, std::string> file_of_task;
  for (const ShardRun& s : shards) {
    const std::string shard = std::to_string(s.run.shard_index) + "/" + std::to_string(s.run.shard_count);
    if (!file_of_shard.emplace(s.run.shard_index, s.file).second)
      throw InputError("bench merge: shard " + shard + " is in both " + file_of_shard[s.run.shard_index] + " and " +
                       s.file);
    for (const TaskRecord& t : s.tasks)
      if (!file_of_task.emplace(t.key, s.file).second)
        throw InputError("bench merge: task '" + t.key + "' is in both " + file_of_task[t.key] + " and " + s.file);
  }
}

}  // namespace

MergeOutcome merge_shards(const std::vector<std::string>& shard_files, const std::string& db_path) {
  if (shard_files.empty()) throw InputError("bench merge: no shard histories given");
  if (db_path.empty()) throw InputError("bench merge: --db is required");
  MergeOutcome out;
  std::vector<ShardRun> shards;
  for (const std::string& file : shard_files) {
    if (std::filesystem::weakly_canonical(file) == std::filesystem::weakly_canonical(db_path))
      throw InputError("bench merge: '" + file + "' is also the --db to merge into");
    try {
      for (ShardRun& s : read_shard_file(file)) shards.push_back(std::move(s));
    } catch (const std::exception& e) {
      std::string why = e.what();
      const std::string prefix = "--db: '" + file + "': ";  // BenchHistory speaks of bench's --db
      if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
      out.refused.push_back(file + ": " + why);
    }
  }
  if (shards.empty())
    throw InputError("bench merge: no shard could be read (" + std::to_string(out.refused.size()) + " refused: " +
                     out.refused.front() + (out.refused.size() > 1 ? ", ..." : "") + ")");
  check_one_sweep(shards);

  const RunRecord& first = shards.front().run;
  out.suite = first.suite;
  out.batch = first.batch;
  out.shard_count = first.shard_count;

  RunRecord merged;
  merged.suite = first.suite;
  merged.suite_file = first.suite_file;
  merged.suite_hash = first.suite_hash;
  merged.commit = first.commit;
  merged.binary = first.binary;
  merged.batch = first.batch;
  merged.shard_index = 0;
  merged.shard_count = 1;
  merged.merged_shards = static_cast<int>(shards.size());
  std::set<std::string> machines, cpus;
  std::vector<TaskRecord> tasks;
  merged.started_at = first.started_at;
  for (ShardRun& s : shards) {
    out.shards_merged.push_back(s.run.shard_index);
    if (s.run.state != "complete") out.shards_unfinished.push_back(s.run.shard_index);
    machines.insert(s.run.machine);
    if (!s.run.cpu.empty()) cpus.insert(s.run.cpu);
    merged.cores = std::max(merged.cores, s.run.cores);
    merged.jobs += s.run.jobs;
    merged.tasks_total += s.run.tasks_total;
    merged.started_at = std::min(merged.started_at, s.run.started_at);
    merged.ended_at = std::max(merged.ended_at, s.run.ended_at);
    for (TaskRecord& t : s.tasks) {
      if (t.node.empty()) t.node = s.run.machine;
      tasks.push_back(std::move(t));
    }
  }
  std::sort(out.shards_merged.begin(), out.shards_merged.end());
  std::sort(out.shards_unfinished.begin(), out.shards_unfinished.end());
  for (int i = 0; i < out.shard_count; ++i)
    if (!std::binary_search(out.shards_merged.begin(), out.shards_merged.end(), i)) out.shards_missing.push_back(i);
  // Suite order is lost across shards; a fixed order keeps merges of one sweep identical.
  std::sort(tasks.begin(), tasks.end(), [](const TaskRecord& a, const TaskRecord& b) { return a.key < b.key; });
  merged.machine = joined(machines, ",");
  merged.cpu = joined(cpus, " | ");
  merged.state = out.complete() ? "complete" : "interrupted";
  if (!out.complete()) merged.ended_at.clear();
  out.tasks = static_cast<int>(tasks.size());

  BenchHistory all(db_path, true);
  if (!merged.batch.empty())
    if (std::optional<RunRecord> earlier = all.merged_batch_run(merged.suite, merged.batch)) {
      if (earlier->suite_hash != merged.suite_hash || earlier->commit != merged.commit)
        throw InputError("bench merge: " + db_path + " has run " + std::to_string(earlier->id) + " of batch '" +
                         merged.batch + "' from another suite version or commit (" + earlier->commit +
                         "); give the batch's shards another --batch name");
      merged.id = earlier->id;
      out.replaced = true;
    }
  out.run_id = all.store_merged_run(merged, tasks);
  return out;
}

}  // namespace multigoal
