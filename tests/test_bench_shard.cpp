// Shards of a suite, their merge and the Slurm array scripts (reports/bench/bench_shard,
// bench_merge, slurm_array), as a user runs them; without a Slurm: the array's scripts are
// run here by bash with the variables Slurm would set. With a real Slurm: test_slurm.cpp.

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/bench/bench_history.hpp"
#include "reports/bench/bench_merge.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/bench/bench_shard.hpp"
#include "reports/bench/bench_suite.hpp"
#include "reports/bench/slurm_array.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;

class Shards : public test_support::ScratchFixture<Shards> {
 public:
  static constexpr const char* kScratchName = "shard-test";
};

// Six quick deterministic tasks (fixed-order solves and a baseline on a paper instance),
// so that shard runs can be compared with a whole run to the last digit.
std::string quick_suite_text(const std::string& name = "quick") {
  return R"({"name": ")" + name + R"(", "time_limit_s": 30,
    "instances": [{"file": ")" + kInstances + R"(/LIN-12A.json"}, {"file": ")" + kInstances + R"(/LIN-12B.json"}],
    "methods": [
      {"name": "paper-order", "command": ["solve", "--order", "reference:paper-multistart"]},
      {"name": "nearest", "command": ["baseline", "--method", "nearest"], "time_limit_s": 20},
      {"name": "uniform", "command": ["solve", "--order", "reference:paper-multistart", "--uniform-mesh"],
       "time_limit_s": 5}]})";
}

std::map<std::string, TaskRecord> tasks_by_key(const std::string& db) {
  const BenchHistory h(db, false);
  const auto runs = h.runs();
  std::map<std::string, TaskRecord> out;
  if (runs.empty()) return out;
  for (auto& t : h.tasks(runs.back().id)) out[t.key] = t;
  return out;
}

TEST(ShardSpecText, ParsesIOverNAndRefusesTheRest) {
  const ShardSpec s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.text(), "2/5");
  EXPECT_TRUE(parse_shard("0/1").whole());
  for (const char* bad : {"", "3", "5/5", "-1/4", "1/0", "a/b", "1/4x", " 1/4", "1//4", "0/10001"}) {
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  }
}

// Every task in exactly one shard, the same partition every time, and shard time totals
// within one task's limit of each other (greedy on limits).
TEST(ShardPartition, CoversEveryTaskOnceBalancedAndFixed) {
  for (const char* name : {"smoke", "nightly", "paper"}) {
    const BenchSuite suite = load_suite(kInstances + "/suites/" + name + ".json");
    const int n = static_cast<int>(suite.tasks.size());
    double longest = 0.0;
    for (const auto& m : suite.methods) longest = std::max(longest, m.time_limit_s);
    for (int count : {1, 2, 3, 7, 16, n, n + 3}) {
      std::vector<int> seen(n, 0);
      for (int i = 0; i < count; ++i) {
        const std::vector<int> mine = shard_tasks(suite, {i, count});
        EXPECT_EQ(mine, shard_tasks(suite, {i, count}));
        EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
        for (int t : mine) ++seen[t];
      }
      EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), n) << name << " " << count;
      const std::vector<double> load = shard_time_limits(suite, count);
      double total = 0.0;
      for (const auto& t : suite.tasks) total += suite.methods[t.method].time_limit_s;
      EXPECT_NEAR(std::accumulate(load.begin(), load.end(), 0.0), total, 1e-9);
      EXPECT_LE(*std::max_element(load.begin(), load.end()) - *std::min_element(load.begin(), load.end()),
                longest + 1e-9)
          << name << " " << count;
    }
  }
}

// Two shards of a batch run separately, then merged: the merged run has every task of a
// whole run exactly once, with the same energies and orders; `report --db` reads it.
TEST_F(Shards, ShardRunsMergeIntoTheWholeRun) {
  const std::string suite = write("quick.json", quick_suite_text());
  const std::string common = " --suite " + quote(suite) + " --time-repeats 1";
  const auto whole = run("bench" + common + " --db " + quote(path("whole.db")));
  ASSERT_EQ(whole.code, 0) << whole.err;
  for (int i = 0; i < 2; ++i) {
    const auto r = run("bench" + common + " --db " + quote(path("s" + std::to_string(i) + ".db")) + " --shard " +
                       std::to_string(i) + "/2 --batch b1");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("3 of 3 tasks recorded"), std::string::npos) << r.out;
  }
  const auto m = run("bench merge " + quote(path("s0.db")) + " " + quote(path("s1.db")) + " --db " +
                     quote(path("merged.db")));
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.out.find("6 tasks from 2 of 2 shards"), std::string::npos) << m.out;

  const auto a = tasks_by_key(path("whole.db")), b = tasks_by_key(path("merged.db"));
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), a.size());
  for (const auto& [key, t] : a) {
    ASSERT_TRUE(b.count(key)) << key;
    EXPECT_EQ(b.at(key).status, t.status) << key;
    ASSERT_TRUE(t.energy && b.at(key).energy) << key;
    EXPECT_EQ(*b.at(key).energy, *t.energy) << key;  // same binary, same deterministic solve
    EXPECT_EQ(b.at(key).order, t.order) << key;
    EXPECT_FALSE(b.at(key).node.empty());
  }
  const BenchHistory merged(path("merged.db"), false);
  const auto runs = merged.runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].state, "complete");
  EXPECT_EQ(runs[0].merged_shards, 2);
  EXPECT_EQ(runs[0].batch, "b1");
  EXPECT_EQ(runs[0].tasks_total, 6);
  EXPECT_EQ(runs[0].tasks_recorded, 6);

  const auto rep = run("report --db " + quote(path("merged.db")) + " --out " + quote(path("rep-merged")));
  EXPECT_EQ(rep.code, 0) << rep.err;
  EXPECT_NE(test_support::read_text(path("rep-merged") + "/index.md").find("Benchmark history: suite quick"),
            std::string::npos);
}

// Synthetic shard histories: shard `index` of `count`, tasks k with key "t<k>", on node.
void write_shard(const std::string& file, int index, int count, const std::vector<int>& task_ids,
                 const std::string& state = "complete", const std::string& batch = "b",
                 const std::string& commit = "c0ffee", const std::string& suite = "s", const std::string& hash = "h") {
  BenchHistory db(file, true);
  RunRecord r;
  r.suite = suite;
  r.suite_hash = hash;
  r.commit = commit;
  r.machine = "node" + std::to_string(index);
  r.started_at = "2026-12-16T00:00:0" + std::to_string(index) + "Z";
  r.state = state;
  r.shard_index = index;
  r.shard_count = count;
  r.batch = batch;
  r.tasks_total = static_cast<int>(task_ids.size());
  r.jobs = 1;
  const auto id = db.begin_run(r);
  if (state == "complete") db.set_run_state(id, "complete", "2026-12-16T01:00:00Z");
  for (int k : task_ids) {
    TaskRecord t;
    t.run_id = id;
    t.key = "t" + std::to_string(k);
    t.instance = "i" + std::to_string(k);
    t.method = "m";
    t.status = "optimal";
    t.energy = 1.0 + k;
    t.wall_time_s = 0.5;
    t.node = r.machine;
    db.record_task(t);
  }
}

TEST_F(Shards, MergeKeepsEveryTaskOnceAndReplacesAnEarlierMergeOfTheBatch) {
  write_shard(path("m0.db"), 0, 3, {0, 3});
  write_shard(path("m1.db"), 1, 3, {1, 4}, "interrupted");  // cancelled halfway
  const std::string all = path("all.db");
  MergeOutcome first = merge_shards({path("m0.db"), path("m1.db")}, all);
  EXPECT_FALSE(first.complete());
  EXPECT_EQ(first.shards_missing, std::vector<int>{2});
  EXPECT_EQ(first.shards_unfinished, std::vector<int>{1});
  EXPECT_EQ(first.tasks, 4);
  // The missing shard ran, the cancelled one was resumed: merged again, complete.
  write_shard(path("m2.db"), 2, 3, {2, 5});
  {
    BenchHistory m1(path("m1.db"), false);
    const auto run = m1.runs().back();
    TaskRecord t = m1.tasks(run.id).front();
    t.key = "t7";
    t.instance = "i7";
    m1.record_task(t);
    m1.set_run_state(run.id, "complete", "2026-12-16T02:00:00Z");
  }
  const MergeOutcome second = merge_shards({path("m0.db"), path("m1.db"), path("m2.db")}, all);
  EXPECT_TRUE(second.complete());
  EXPECT_TRUE(second.replaced);
  EXPECT_EQ(second.run_id, first.run_id);
  const BenchHistory h(all, false);
  ASSERT_EQ(h.runs().size(), 1u);
  const RunRecord r = h.runs()[0];
  EXPECT_EQ(r.state, "complete");
  EXPECT_EQ(r.machine, "node0,node1,node2");
  EXPECT_EQ(r.merged_shards, 3);
  std::multiset<std::string> keys;
  std::map<std::string, std::string> node;
  for (const auto& t : h.tasks(r.id)) {
    keys.insert(t.key);
    node[t.key] = t.node;
  }
  EXPECT_EQ(keys, (std::multiset<std::string>{"t0", "t1", "t2", "t3", "t4", "t5", "t7"}));
  EXPECT_EQ(node["t4"], "node1");
  EXPECT_EQ(node["t5"], "node2");
}

// Shards of different sweeps are refused as a whole and the target is left as it was;
// a corrupt or missing file is refused by name and the rest is merged.
TEST_F(Shards, MergeRefusesMixedSweepsWholeAndBadFilesByName) {
  write_shard(path("r0.db"), 0, 2, {0});
  write_shard(path("r1.db"), 1, 2, {1});
  write_shard(path("r1-suite.db"), 1, 2, {1}, "complete", "b", "c0ffee", "other");
  write_shard(path("r1-hash.db"), 1, 2, {1}, "complete", "b", "c0ffee", "s", "h2");
  write_shard(path("r1-commit.db"), 1, 2, {1}, "complete", "b", "deadbee");
  write_shard(path("r1-batch.db"), 1, 2, {1}, "complete", "b2");
  write_shard(path("r1-count.db"), 1, 3, {1});
  write_shard(path("r0-again.db"), 0, 2, {2});
  write_shard(path("r1-dupe.db"), 1, 2, {0});
  const std::string target = path("target.db");
  write_shard(target, 0, 1, {9}, "complete", "", "c0ffee", "earlier");  // a history with a run already
  const std::vector<std::pair<std::string, std::string>> mixed = {
      {"r1-suite.db", "different suites"}, {"r1-hash.db", "different suites"},
      {"r1-commit.db", "different commits"}, {"r1-batch.db", "different batches"},
      {"r1-count.db", "different shard counts"}, {"r0-again.db", "shard 0/2 is in both"},
      {"r1-dupe.db", "task 't0' is in both"}};
  for (const auto& [file, needle] : mixed) {
    const auto r = run("bench merge " + quote(path("r0.db")) + " " + quote(path(file)) + " --db " + quote(target));
    EXPECT_EQ(r.code, 2) << file;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  }
  EXPECT_EQ(BenchHistory(target, false).runs().size(), 1u);

  std::ofstream(path("corrupt.db")) << std::string(4096, 'x');
  const auto r = run("bench merge " + quote(path("r0.db")) + " " + quote(path("corrupt.db")) + " " +
                     quote(path("absent.db")) + " " + quote(path("r1.db")) + " --db " + quote(target));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("refused " + path("corrupt.db") + ": not a multigoal bench history"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("refused " + path("absent.db") + ": no such file"), std::string::npos) << r.err;
  const BenchHistory h(target, false);
  const auto runs = h.runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].suite, "earlier");
  EXPECT_EQ(h.tasks(runs[0].id).size(), 1u);
  EXPECT_EQ(runs[1].tasks_recorded, 2);
  EXPECT_EQ(runs[1].state, "interrupted");  // files were refused: not known to be whole
}

// A shard of a batch resumed after it finished runs nothing; one stopped halfway runs
// only its missing tasks, in the same run.
TEST_F(Shards, ResumingABatchShardRunsOnlyWhatIsMissing) {
  const std::string suite = write("resume.json", quick_suite_text("resume"));
  const BenchSuite loaded = load_suite(suite);
  const std::string db = path("resume-shard.db");
  const std::string args = "bench --suite " + quote(suite) + " --db " + quote(db) +
                           " --shard 1/2 --batch night --resume --time-repeats 1";
  {
    // As a cancelled array task leaves it: the run "interrupted" after its first task.
    BenchHistory h(db, true);
    RunRecord r;
    r.suite = "resume";
    r.suite_hash = loaded.hash;
    r.commit = describe_commit();
    r.started_at = utc_now();
    r.state = "interrupted";
    r.shard_index = 1;
    r.shard_count = 2;
    r.batch = "night";
    r.tasks_total = 3;
    const auto id = h.begin_run(r);
    TaskRecord t;
    t.run_id = id;
    t.key = loaded.tasks[shard_tasks(loaded, {1, 2}).front()].key;
    t.status = "optimal";
    t.energy = 123.0;  // a marker: a task run again would have its real energy
    h.record_task(t);
  }
  const auto first = run(args);
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_NE(first.out.find("3 of 3 tasks recorded (1 before, 2 now"), std::string::npos) << first.out;
  const auto again = run(args);
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("complete already: nothing to run"), std::string::npos) << again.err;
  const BenchHistory h(db, false);
  ASSERT_EQ(h.runs().size(), 1u);
  const auto tasks = h.tasks(h.runs()[0].id);
  EXPECT_EQ(tasks.size(), 3u);
  EXPECT_EQ(tasks.front().energy, std::optional<double>(123.0));

  // A run begun by another build is not continued: one run measures one commit.
  {
    BenchHistory h2(path("resume-other.db"), true);
    RunRecord r;
    r.suite = "resume";
    r.suite_hash = loaded.hash;
    r.commit = "0123456789abcdef0123456789abcdef01234567";
    r.started_at = utc_now();
    r.state = "interrupted";
    r.shard_index = 1;
    r.shard_count = 2;
    r.batch = "night";
    h2.begin_run(r);
  }
  const auto other = run("bench --suite " + quote(suite) + " --db " + quote(path("resume-other.db")) +
                         " --shard 1/2 --batch night --resume");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("measured commit 0123456789abcdef"), std::string::npos) << other.err;
}

// A short task is run --time-repeats times: its row keeps every sample and their median.
TEST_F(Shards, ShortTasksAreRepeatedForTheirMedianTime) {
  const std::string suite = write("repeat.json", R"({"name": "repeat",
    "instances": [{"file": ")" + kInstances + R"(/LIN-12A.json"}],
    "methods": [{"command": ["solve", "--order", "reference:paper-multistart"]}]})");
  const auto r = run("bench --suite " + quote(suite) + " --db " + quote(path("repeat.db")) +
                     " --time-repeats 3 --short-task 1000");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto t = tasks_by_key(path("repeat.db")).begin()->second;
  ASSERT_EQ(t.time_samples.size(), 3u);
  std::vector<double> sorted = t.time_samples;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_TRUE(t.wall_time_s);
  EXPECT_EQ(*t.wall_time_s, sorted[1]);
  EXPECT_TRUE(t.error.empty()) << t.error;  // the repeats gave the same result
  // CPU time and peak memory of the child (wait4): a solve of LIN-12A works for tens of
  // milliseconds at least, and its process holds a few MiB at least.
  ASSERT_TRUE(t.cpu_time_s && t.max_rss_mb);
  EXPECT_GT(*t.cpu_time_s, 0.01);
  EXPECT_LE(*t.cpu_time_s, 3 * t.process_time_s + 0.1);
  EXPECT_GT(*t.max_rss_mb, 2.0);
  EXPECT_LT(*t.max_rss_mb, 4096.0);
  const auto once = run("bench --suite " + quote(suite) + " --db " + quote(path("once.db")) + " --short-task 0");
  ASSERT_EQ(once.code, 0) << once.err;
  EXPECT_TRUE(tasks_by_key(path("once.db")).begin()->second.time_samples.empty());
  EXPECT_EQ(run("bench --suite " + quote(suite) + " --db " + quote(path("x.db")) + " --time-repeats 0").code, 2);
}

// The array scripts, written for a suite whose limits give a known time, and run here by
// bash as Slurm would run them (SLURM_ARRAY_TASK_ID set): the merged history is complete.
TEST_F(Shards, SlurmScriptsHaveDerivedLimitsAndRunAsAnArray) {
  const std::string suite = write("array.json", quick_suite_text("array"));
  const std::string out = path("array-run");
  const auto w = run("bench slurm --suite " + quote(suite) + " --out " + quote(out) +
                     " --shards 2 --array-limit 1 --partition debug --exclusive --jobs 2 --kill-grace 5 "
                     "--time-repeats 1 --time-margin 1.5 --startup 60 --mem-per-task 1500");
  ASSERT_EQ(w.code, 0) << w.err;
  const std::string script = test_support::read_text(out + "/shards.sbatch");
  // Limits 30, 30, 20, 20, 5, 5 dealt longest first to the lighter shard: {30, 20, 5} each;
  // each task plus 2 x 5 s grace: 85 s over 2 jobs, not below the longest task (40 s):
  // 42.5 s x 1.5 + 60 s = 123.75 s, rounded up to 3 min.
  for (const char* line : {"#SBATCH --array=0-1%1\n", "#SBATCH --cpus-per-task=2\n", "#SBATCH --mem=3000M\n",
                           "#SBATCH --time=0-00:03:00\n", "#SBATCH --partition=debug\n", "#SBATCH --exclusive\n",
                           "--shard \"$I/2\"", "--resume", "--jobs 2"})
    EXPECT_NE(script.find(line), std::string::npos) << line << "\n" << script;
  const json batch = json::parse(test_support::read_text(out + "/batch.json"));
  EXPECT_NE(script.find("--batch '" + batch["batch"].get<std::string>() + "'"), std::string::npos);

  // Written again into the same folder: the same batch (a resubmission resumes it); a
  // folder of another suite is refused.
  ASSERT_EQ(run("bench slurm --suite " + quote(suite) + " --out " + quote(out) + " --shards 2").code, 0);
  EXPECT_EQ(json::parse(test_support::read_text(out + "/batch.json"))["batch"], batch["batch"]);
  const auto other = run("bench slurm --suite " + quote(kInstances + "/suites/smoke.json") + " --out " + quote(out));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("use another --out"), std::string::npos) << other.err;

  // Slurm's part, played by bash: each array task, then the merge.
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(std::system(("SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash " + quote(out + "/shards.sbatch") +
                           " >>" + quote(out + "/bash.log") + " 2>&1")
                              .c_str()),
              0)
        << test_support::read_text(out + "/bash.log");
  EXPECT_EQ(std::system(("bash " + quote(out + "/merge.sbatch") + " >>" + quote(out + "/bash.log") + " 2>&1").c_str()),
            0)
      << test_support::read_text(out + "/bash.log");
  EXPECT_EQ(test_support::read_text(out + "/merge.exit"), "0\n");
  const auto merged = tasks_by_key(out + "/history.db");
  EXPECT_EQ(merged.size(), 6u);
  EXPECT_EQ(BenchHistory(out + "/history.db", false).runs().back().state, "complete");
  // Without the array's variable the script refuses to run rather than guess a shard.
  EXPECT_NE(std::system(("bash " + quote(out + "/shards.sbatch") + " >/dev/null 2>&1").c_str()), 0);

  const auto spaced = run("bench slurm --suite " + quote(suite) + " --out " + quote(path("with space")));
  EXPECT_EQ(spaced.code, 2);
  EXPECT_NE(spaced.err.find("#SBATCH lines cannot hold"), std::string::npos) << spaced.err;
  for (const char* bad : {"--shards -1", "--jobs 0", "--time-margin 0.5", "--mem-per-task 1", "--wait"}) {
    const auto r = run("bench slurm --suite " + quote(suite) + " --out " + quote(path("bad-array")) + " " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.err;
  }
}

TEST(SlurmTime, WholeMinutesRoundedUp) {
  EXPECT_EQ(slurm_time(0), "0-00:01:00");
  EXPECT_EQ(slurm_time(61), "0-00:02:00");
  EXPECT_EQ(slurm_time(3600), "0-01:00:00");
  EXPECT_EQ(slurm_time(86400 + 90 * 60), "1-01:30:00");
}

}  // namespace
