#include "reports/bench/slurm_array.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/file_write.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "reports/bench/bench_history.hpp"
#include "reports/bench/bench_runner.hpp"  // bench_option_table
#include "reports/bench/bench_shard.hpp"
#include "run/slurm_jobs.hpp"

namespace multigoal {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// utc_now() without separators, for a name: "20261216T061500Z".
std::string utc_stamp() {
  std::string stamp;
  for (char c : utc_now())
    if (c != '-' && c != ':') stamp += c;
  return stamp;
}

// Wall time of one array task, before the margin.
double shard_seconds(const BenchSuite& suite, const std::vector<int>& tasks, const SlurmArrayOptions& o) {
  double work = 0.0, longest = 0.0;
  for (int t : tasks) {
    const double limit = suite.methods[suite.tasks[t].method].time_limit_s;
    const double one = limit + 2 * o.kill_grace_s;
    work += one + (o.time_repeats - 1) * std::min(o.short_task_s, limit);
    longest = std::max(longest, one);
  }
  return std::max(work / o.jobs, longest);
}

std::string batch_for(const BenchSuite& suite, const fs::path& dir, int shards) {
  const fs::path file = dir / "batch.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return suite.name + "-" + utc_stamp() + "-" + std::to_string(::getpid());
  json b;
  try {
    std::ifstream in(file);
    b = json::parse(in);
  } catch (const std::exception& e) {
    throw InputError("bench slurm: " + file.string() + " is unreadable (" + e.what() + "); use another --out");
  }
  if (b.value("suite_hash", "") != suite.hash || b.value("shards", 0) != shards)
    throw InputError("bench slurm: " + dir.string() + " holds batch '" + b.value("batch", "") + "' of suite '" +
                     b.value("suite", "") + "' (hash " + b.value("suite_hash", "") + ", " +
                     std::to_string(b.value("shards", 0)) + " shards), not of suite '" + suite.name + "' (hash " +
                     suite.hash + ", " + std::to_string(shards) + " shards): use another --out");
  return b.value("batch", "");
}

std::string shards_script(const BenchSuite& suite, const SlurmArrayOptions& o, const fs::path& dir,
                          const std::string& batch, int shards, double seconds, int mem_mb) {
  std::ostringstream s;
  const std::string n = std::to_string(shards);
  s << "#!/bin/bash\n"
    << "# multigoal bench slurm: suite '" << suite.name << "' (hash " << suite.hash << "), " << suite.tasks.size()
    << " tasks in " << n << " shards, batch " << batch << ".\n"
    << "# Array task I runs shard I/" << n << " into shards/shard-I.db, resuming it if it ran before:\n"
    << "# after a cancel or a time-out, `sbatch --array=I " << (dir / "shards.sbatch").string()
    << "` finishes shard I, then `sbatch " << (dir / "merge.sbatch").string() << "` merges again.\n";
  s << sbatch_lines({"mg-" + suite.name, "0-" + std::to_string(shards - 1) +
                                             (o.array_limit > 0 ? "%" + std::to_string(o.array_limit) : ""),
                     o.jobs, mem_mb, seconds, (dir / "logs" / "shard-%a.log").string(), o.partition, o.exclusive});
  char grace[32], shortest[32];
  std::snprintf(grace, sizeof grace, "%g", o.kill_grace_s);
  std::snprintf(shortest, sizeof shortest, "%g", o.short_task_s);
  s << "set -u\n"
    << "I=${SLURM_ARRAY_TASK_ID:?run this script with sbatch (an array task)}\n"
    << "echo \"[$(date -u +%FT%TZ)] shard $I/" << n << " on $(hostname), job ${SLURM_JOB_ID:-?}\"\n"
    << "exec " << shell_quoted(o.binary) << " bench --suite " << shell_quoted(suite.file) << " --db "
    << shell_quoted((dir / "shards").string()) << "/shard-$I.db --shard \"$I/" << n << "\" --batch " << shell_quoted(batch)
    << " --resume --jobs " << o.jobs << " --kill-grace " << grace << " --time-repeats " << o.time_repeats
    << " --short-task " << shortest << "\n";
  return s.str();
}

std::string merge_script(const BenchSuite& suite, const SlurmArrayOptions& o, const fs::path& dir,
                         const std::string& batch, int shards) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# multigoal bench slurm: merges the " << shards << " shard histories of batch " << batch
    << " into history.db; its exit code goes to merge.exit (0: every task of every shard, 3: some missing).\n";
  s << sbatch_lines({"mg-" + suite.name + "-merge", "", 1, 1024, 1800, (dir / "logs" / "merge.log").string(),
                     o.partition});
  s << "set -u\n"
    << "D=" << shell_quoted(dir.string()) << "\n"
    << "shopt -s nullglob\n"
    << "echo \"[$(date -u +%FT%TZ)] merge on $(hostname), job ${SLURM_JOB_ID:-?}\"\n"
    << shell_quoted(o.binary) << " bench merge \"$D\"/shards/shard-*.db --db \"$D/history.db\"\n"
    << exit_code_to_merge_exit();
  return s.str();
}

}  // namespace

const OptionTable<SlurmArrayOptions>& slurm_array_option_table() {
  using namespace option_range;
  using O = SlurmArrayOptions;
  const auto& bench = bench_option_table();
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("shards", "--shards", &O::shards, closed(1, kMaxShards), "Array tasks",
                  "one per task, at most 64")
          .number("array_limit", "--array-limit", &O::array_limit, at_least(1), "Array tasks running at once",
                  "no limit")
          .text("partition", "--partition", &O::partition, "Slurm partition (default: the cluster's)")
          .flag("exclusive", "--exclusive", &O::exclusive,
                "A whole node per array task (times comparable across tasks)")
          .number("jobs", "--jobs", &O::jobs, closed(1, 256),
                  "Tasks run at once in each array task (bench --jobs, its --cpus-per-task)")
          .same_as(bench.spec("kill_grace_s"), &O::kill_grace_s)
          .same_as(bench.spec("time_repeats"), &O::time_repeats)
          .same_as(bench.spec("short_task_s"), &O::short_task_s)
          .number("time_margin", "--time-margin", &O::time_margin, at_least(1),
                  "Factor on the derived time per array task")
          .number("startup_s", "--startup", &O::startup_s, at_least(0), "Seconds added to the time per array task")
          .number("mem_per_task_mb", "--mem-per-task", &O::mem_per_task_mb, at_least(64),
                  "MiB per task run at once (--mem = jobs x this)")
          .flag("submit", "--submit", &O::submit, "Submit the array and the merge with sbatch")
          .flag("wait", "--wait", &O::wait,
                "With --submit: wait until the merge job has ended; exit with its exit code")
          .number("poll_s", "", &O::poll_s, above(0), "Seconds between two looks at the queue while waiting");
  return table;
}

void SlurmArrayOptions::validate() const {
  check_slurm_request(out_dir, binary, partition, submit, wait, "bench slurm");
  slurm_array_option_table().validate(*this);
}
SlurmArrayOutcome write_slurm_array(const BenchSuite& suite, const SlurmArrayOptions& o,
                                    const SlurmProgress& progress) {
  o.validate();
  auto say = [&progress](const std::string& line) {
    if (progress) progress(line);
  };
  if (suite.tasks.empty()) throw InputError("bench slurm: suite '" + suite.name + "' has no tasks");
  const fs::path dir = fs::absolute(o.out_dir).lexically_normal();
  std::error_code ec;
  for (const char* sub : {"shards", "logs"}) {
    fs::create_directories(dir / sub, ec);
    if (ec) throw InputError("--out: cannot create '" + (dir / sub).string() + "': " + ec.message());
  }
  const int shards = o.shards > 0 ? std::min<int>(o.shards, static_cast<int>(suite.tasks.size()))
                                  : std::min<int>(64, static_cast<int>(suite.tasks.size()));

  SlurmArrayOutcome out;
  out.dir = dir.string();
  out.shards = shards;
  out.batch = batch_for(suite, dir, shards);
  double seconds = 0.0;
  for (int i = 0; i < shards; ++i) seconds = std::max(seconds, shard_seconds(suite, shard_tasks(suite, {i, shards}), o));
  out.time_limit_s = seconds * o.time_margin + o.startup_s;
  out.mem_mb = o.mem_per_task_mb * o.jobs;

  BenchSuite absolute = suite;
  absolute.file = fs::absolute(suite.file).lexically_normal().string();
  write_file_atomically((dir / "shards.sbatch").string(),
                        shards_script(absolute, o, dir, out.batch, shards, out.time_limit_s, out.mem_mb));
  write_file_atomically((dir / "merge.sbatch").string(), merge_script(absolute, o, dir, out.batch, shards));
  json b = {{"batch", out.batch},        {"suite", suite.name},   {"suite_file", absolute.file},
            {"suite_hash", suite.hash},  {"tasks", suite.tasks.size()}, {"shards", shards},
            {"jobs_per_shard", o.jobs},  {"time_limit", slurm_time(out.time_limit_s)},
            {"mem_mb", out.mem_mb},      {"binary", o.binary}};
  write_file_atomically((dir / "batch.json").string(), b.dump(1) + "\n");
  say("wrote " + (dir / "shards.sbatch").string() + " (" + std::to_string(shards) + " array tasks, " +
      slurm_time(out.time_limit_s) + " and " + std::to_string(out.mem_mb) + " MiB each) and " +
      (dir / "merge.sbatch").string() + "; batch " + out.batch);
  if (!o.submit) return out;

  fs::remove(dir / "merge.exit", ec);  // a stale code must not pass for this merge's
  out.array_job = submit_job({"sbatch", "--parsable", (dir / "shards.sbatch").string()}, "bench slurm");
  out.merge_job =
      submit_job({"sbatch", "--parsable", "--dependency=afterany:" + out.array_job, (dir / "merge.sbatch").string()},
                 "bench slurm");
  write_file_atomically((dir / "jobs.json").string(),
                        json{{"array_job", out.array_job}, {"merge_job", out.merge_job}}.dump(1) + "\n");
  say("submitted: array job " + out.array_job + ", merge job " + out.merge_job + " (afterany)");
  if (!o.wait) return out;

  wait_for_job(out.merge_job, o.poll_s, "bench slurm", {out.array_job, out.merge_job},
               [&](const std::string& line) { say(line); });
  std::ifstream in(dir / "merge.exit");
  if (!(in >> out.merge_exit_code))
    throw InputError("bench slurm: merge job " + out.merge_job + " ended without writing " +
                     (dir / "merge.exit").string() + " (cancelled or failed before its end; see " +
                     (dir / "logs" / "merge.log").string() + ")");
  say("merge job " + out.merge_job + " ended with exit code " + std::to_string(out.merge_exit_code) + ": " +
      (dir / "history.db").string());
  return out;
}

}  // namespace multigoal
