// `bench slurm` and `bnb slurm` against a real Slurm: a private single-node cluster
// (munge, slurmctld, slurmd from Debian's slurm-wlm) started by tests/slurm/private_slurm.sh
// in a scratch folder and stopped by pid afterwards. The smoke suite goes through the job
// array and the dependent merge; one shard is cancelled mid-run with scancel and finishes
// when the sweep is submitted again; the merged history then holds every task exactly
// once, with the energies of a local `bench` of the same suite. A 12-waypoint tree in 8
// parts proves the optimum of one process, with a certificate that passes the check.
//
// Without Slurm installed (or not as root: slurmd must be) the test is skipped, unless
// MULTIGOAL_REQUIRE_SLURM is set, as .ci/test.sh sets it: then it fails.

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/bench/bench_history.hpp"
#include "reports/history_report.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;
const std::string kPrivateSlurm = std::string(MULTIGOAL_TESTS_DIR) + "/slurm/private_slurm.sh";

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

// stdout of a shell command (stderr to the test's output), and its exit code.
std::pair<int, std::string> shell(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return {-1, ""};
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

class RealSlurm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test_support::make_scratch("slurm-test");
    // munged refuses a socket below a folder that not everyone may enter (mkdtemp: 0700).
    fs::permissions(dir_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
    for (const char* p : {"sbatch", "squeue", "scancel", "slurmctld", "slurmd", "munged"})
      if (!on_path(p) && !fs::exists(std::string("/usr/sbin/") + p)) why_not_ += std::string(why_not_.empty() ? "" : ", ") + p;
    if (!why_not_.empty()) {
      why_not_ = "not installed: " + why_not_ + " (.ci/install-deps.sh installs slurm-wlm and munge)";
      return;
    }
    if (::geteuid() != 0) {
      why_not_ = "not root: a private slurmd must run as root here";
      return;
    }
    const auto [code, out] = shell("bash " + quote(kPrivateSlurm) + " start " + quote((dir_ / "slurm").string()));
    const std::string prefix = "export SLURM_CONF=";
    if (code != 0 || out.rfind(prefix, 0) != 0) {
      why_not_ = "private_slurm.sh start failed (exit code " + std::to_string(code) + "): " + out;
      return;
    }
    ::setenv("SLURM_CONF", out.substr(prefix.size()).c_str(), 1);
    started_ = true;
  }
  static void TearDownTestSuite() {
    if (started_) shell("bash " + quote(kPrivateSlurm) + " stop " + quote((dir_ / "slurm").string()));
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    if (started_) return;
    if (std::getenv("MULTIGOAL_REQUIRE_SLURM")) FAIL() << "no Slurm to test against: " << why_not_;
    GTEST_SKIP() << why_not_;
  }
  static test_support::CommandRun run(const std::string& args) { return test_support::run_multigoal(dir_, args); }
  static fs::path dir_;
  static std::string why_not_;
  static bool started_;
};
fs::path RealSlurm::dir_;
std::string RealSlurm::why_not_;
bool RealSlurm::started_ = false;

bool listed_by_squeue(const std::string& job) {
  const auto [code, out] = shell("squeue -h -j " + job + " -o %T 2>/dev/null");
  return code == 0 && !out.empty() && out.find("COMPLETED") == std::string::npos &&
         out.find("CANCELLED") == std::string::npos && out.find("FAILED") == std::string::npos &&
         out.find("TIMEOUT") == std::string::npos;
}

template <class Condition>
bool wait_for(Condition done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return done();
}

struct ShardState {
  std::string state;
  std::int64_t run_id = 0;
  std::vector<TaskRecord> tasks;
};

ShardState read_shard(const std::string& db) {
  ShardState s;
  std::error_code ec;
  if (!fs::exists(db, ec)) return s;
  try {
    const BenchHistory h(db, false);
    const auto runs = h.runs();
    if (runs.empty()) return s;
    s.state = runs.back().state;
    s.run_id = runs.back().id;
    s.tasks = h.tasks(s.run_id);
  } catch (const std::exception&) {
    // being created this very moment: not there yet
  }
  return s;
}

TEST_F(RealSlurm, SmokeSuiteAsAJobArrayWithACancelledShardResumed) {
  const std::string suite = kInstances + "/suites/smoke.json";
  const std::string out = (dir_ / "sweep").string();
  const std::string slurm_args =
      "bench slurm --suite " + quote(suite) + " --out " + quote(out) + " --shards 4 --mem-per-task 1024 --submit";

  // First submission; shard 0 is cancelled once it has recorded a task (its last task is
  // a 10-s bnb or Bonmin, so there is time to catch it halfway).
  const auto submitted = run(slurm_args);
  ASSERT_EQ(submitted.code, 0) << submitted.err;
  const json jobs = json::parse(test_support::read_text(out + "/jobs.json"));
  const std::string array_job = jobs["array_job"], merge_job = jobs["merge_job"];
  const std::string shard0 = out + "/shards/shard-0.db";
  ASSERT_TRUE(wait_for([&] { return !read_shard(shard0).tasks.empty(); }, 90))
      << "shard 0 recorded no task; squeue: " << shell("squeue -a 2>&1").second;
  const ShardState before_cancel = read_shard(shard0);
  ASSERT_NE(before_cancel.state, "complete") << "shard 0 finished before it could be cancelled";
  ASSERT_EQ(shell("scancel " + array_job + "_0").first, 0);
  ASSERT_TRUE(wait_for([&] { return !listed_by_squeue(array_job + "_0"); }, 60));
  const ShardState cancelled = read_shard(shard0);
  EXPECT_EQ(cancelled.state, "interrupted");
  const std::size_t rows_at_cancel = cancelled.tasks.size();
  EXPECT_GE(rows_at_cancel, 1u);
  // The merge (afterany) still runs, and says the sweep is incomplete.
  ASSERT_TRUE(wait_for([&] { return !listed_by_squeue(merge_job); }, 120));
  EXPECT_EQ(test_support::read_text(out + "/merge.exit"), "3\n") << test_support::read_text(out + "/logs/merge.log");

  // Submitted again into the same folder: the same batch, so finished shards run nothing
  // and shard 0 resumes in its own run; --wait returns the merge's exit code.
  const auto again = run(slurm_args + " --wait");
  ASSERT_EQ(again.code, 0) << again.err << test_support::read_text(out + "/logs/merge.log");
  const ShardState resumed = read_shard(shard0);
  EXPECT_EQ(resumed.run_id, cancelled.run_id);
  EXPECT_EQ(resumed.state, "complete");
  ASSERT_GT(resumed.tasks.size(), rows_at_cancel) << "the cancel came after shard 0's last task";
  for (std::size_t k = 0; k < rows_at_cancel; ++k)
    EXPECT_EQ(resumed.tasks[k].ended_at, cancelled.tasks[k].ended_at) << "a task recorded before the cancel ran again";
  for (int i = 1; i < 4; ++i)
    EXPECT_NE(test_support::read_text(out + "/logs/shard-" + std::to_string(i) + ".log").find("complete already"),
              std::string::npos)
        << "shard " << i;

  // Every task exactly once, as a local bench of the same suite has them.
  const auto local = run("bench --suite " + quote(suite) + " --db " + quote((dir_ / "local.db").string()) +
                         " --jobs 2");
  ASSERT_EQ(local.code, 0) << local.err;
  auto by_key = [](const std::string& db) {
    const BenchHistory h(db, false);
    std::multimap<std::string, TaskRecord> m;
    for (auto& t : h.tasks(h.runs().back().id)) m.emplace(t.key, t);
    return m;
  };
  const auto merged = by_key(out + "/history.db"), alone = by_key((dir_ / "local.db").string());
  EXPECT_EQ(merged.size(), alone.size());
  const BenchHistory history(out + "/history.db", false);
  ASSERT_EQ(history.runs().size(), 1u);
  EXPECT_EQ(history.runs()[0].state, "complete");
  EXPECT_EQ(history.runs()[0].merged_shards, 4);
  int compared = 0;
  for (const auto& [key, t] : alone) {
    ASSERT_EQ(merged.count(key), 1u) << key;
    const TaskRecord& m = merged.find(key)->second;
    EXPECT_EQ(m.status == "failed", t.status == "failed") << key;
    if (stopped_by_time_limit(t.result_json) || stopped_by_time_limit(m.result_json)) continue;
    EXPECT_EQ(m.status, t.status) << key;
    EXPECT_EQ(m.energy, t.energy) << key;  // equal to the last digit
    EXPECT_EQ(m.order, t.order) << key;
    ++compared;
  }
  EXPECT_GE(compared, 10);  // of the 16 tasks, bnb and Bonmin (4) stop at their limit
  std::printf("shard 0: %zu of %zu tasks recorded when cancelled, %zu after the resubmission; merged %zu tasks, "
              "local %zu; %d energies compared equal\n",
              rows_at_cancel, resumed.tasks.size(), resumed.tasks.size(), merged.size(), alone.size(), compared);
}

// A 12-waypoint tree split by bnb slurm's ramp-up into 8 parts, each an array task, the
// merge a dependent job: it proves the optimum one process proves, and its merged
// certificate passes check-certificate (a second derivation, on a finer mesh).
TEST_F(RealSlurm, ATwelveWaypointTreeInEightPartsProvesWhatOneProcessProves) {
  const std::string lin = quote(kInstances + "/LIN-12A.json");
  const std::string one_file = (dir_ / "bnb-one.json").string();
  const auto one = run("bnb " + lin + " --jobs 2 --quiet --out " + quote(one_file));
  ASSERT_EQ(one.code, 0) << one.err;
  const json alone = json::parse(test_support::read_text(one_file));
  ASSERT_EQ(alone.at("search_outcome"), "complete");

  const std::string out = (dir_ / "bnb-tree").string();
  const auto split = run("bnb slurm " + lin + " --out " + quote(out) +
                         " --parts 8 --ramp-up-open 8 --time-limit 300 --jobs 1 --startup 60 --submit --wait");
  ASSERT_EQ(split.code, 0) << split.err << test_support::read_text(out + "/logs/merge.log");
  const json tree = json::parse(test_support::read_text(out + "/tree.json"));
  ASSERT_EQ(tree.at("parts").size(), 8u);
  const json merge = json::parse(test_support::read_text(out + "/merge.json"));
  EXPECT_TRUE(merge.at("proven").get<bool>());
  ASSERT_EQ(merge.at("parts").size(), 8u);
  for (const json& part : merge.at("parts")) {
    EXPECT_EQ(part.at("state"), "merged") << part.dump();
    EXPECT_EQ(part.at("search_outcome"), "complete") << part.dump();
  }
  const double energy = alone.at("energy").get<double>();
  EXPECT_NEAR(merge.at("incumbent").at("energy").get<double>(), energy, 1e-6 * energy);
  EXPECT_EQ(test_support::read_text(out + "/merge.exit"), "0\n");

  const auto checked = run("check-certificate " + quote(out + "/certificate.json") + " --jobs 2");
  EXPECT_EQ(checked.code, 0) << checked.out << checked.err;
  EXPECT_NE(checked.out.find("standing for 479001600 of the 479001600 orders"), std::string::npos) << checked.out;
  std::printf("one process: %.6f in %.1f s; 8 parts: %.6f, %s\n", energy, alone.at("wall_time_s").get<double>(),
              merge.at("incumbent").at("energy").get<double>(), merge.at("tree").dump().c_str());
}

}  // namespace
