// The tools around a benchmark history, as a user runs them: bench init (a starter
// suite), bench prune (keeping a history small) and reports/bench/nightly.sh (one night).

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/bench/bench_history.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/bench/bench_suite.hpp"
#include "reports/history_report.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
using test_support::quote;
using test_support::read_text;

class BenchTools : public test_support::ScratchFixture<BenchTools> {
 public:
  static constexpr const char* kScratchName = "bench-tools-test";
};

// With jobs counting cores (paper): a task takes its --jobs, single-core tasks later in
// the suite fill in beside a running one, and a task of every core runs alone.
TEST(BenchScheduling, SingleCoreTasksFillInAndAllCoreTasksRunAlone) {
  SuiteMethod m;
  m.command = {"heuristic", "--jobs", "2"};
  EXPECT_EQ(task_cores(m, 2), 2);
  m.command = {"heuristic", "--jobs", "0"};
  EXPECT_EQ(task_cores(m, 4), 4);  // 0: every core
  m.command = {"heuristic", "--jobs", "8"};
  EXPECT_EQ(task_cores(m, 2), 2);  // more than there are: all, alone
  m.command = {"bonmin", "--quiet"};
  EXPECT_EQ(task_cores(m, 2), 1);

  std::vector<int> waiting{2, 1, 1, 2, 1};  // cores per task, 0 once started
  EXPECT_EQ(next_task_to_start(waiting, 2, 0), 0);
  waiting[0] = 0;
  EXPECT_EQ(next_task_to_start(waiting, 0, 1), -1);  // the 2-core task has the machine
  EXPECT_EQ(next_task_to_start(waiting, 2, 0), 1);
  waiting[1] = 0;
  EXPECT_EQ(next_task_to_start(waiting, 1, 1), 2);   // beside it
  waiting[2] = 0;
  EXPECT_EQ(next_task_to_start(waiting, 0, 2), -1);
  EXPECT_EQ(next_task_to_start(waiting, 1, 1), 4);   // past the 2-core task that does not fit
  EXPECT_EQ(next_task_to_start(waiting, 2, 0), 3);
  EXPECT_EQ(next_task_to_start({3}, 2, 0), 0);       // wants more than there is: alone
  EXPECT_EQ(next_task_to_start({0, 0}, 2, 0), -1);   // nothing left
}

// The example of docs/benchmarks.md is a suite the reader takes, every key in use.
TEST_F(BenchTools, TheDocumentedExampleSuiteLoads) {
  const std::string doc = read_text(std::string(MULTIGOAL_TESTS_DIR) + "/../docs/benchmarks.md");
  const std::size_t mark = doc.find("<!-- example suite -->");
  ASSERT_NE(mark, std::string::npos);
  const std::size_t begin = doc.find("```json\n", mark) + 8, end = doc.find("```", begin);
  const std::string text = doc.substr(begin, end - begin);
  const BenchSuite suite =
      suite_from_json(nlohmann::json::parse(text), std::string(MULTIGOAL_INSTANCES_DIR) + "/suites", text);
  EXPECT_EQ(suite.name, "mine");
  EXPECT_EQ(suite.instances.size(), 5u);  // three files, two seeds of the lattice
  // heuristic: 5 instances x 2 seeds; nearest: 5; bnb: the two lattices
  EXPECT_EQ(suite.tasks.size(), 10u + 5u + 2u);
  for (const auto& m : suite.methods)
    if (m.name == "bnb-20s") {
      EXPECT_EQ(m.time_limit_s, 20.0);
    }
}

TEST_F(BenchTools, InitWritesASuiteThatRunsAndNeverReplacesAFile) {
  std::filesystem::create_directories(path("mine"));
  const std::string instance = path("mine/LIN-12A.json");
  std::filesystem::copy_file(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json", instance);
  const std::string far = std::string(MULTIGOAL_INSTANCES_DIR) + "/LAT-12.json";
  const auto r = run("bench init " + quote(path("mine/nightly.json")) + " " + quote(instance) + " " + quote(far));
  ASSERT_EQ(r.code, 0) << r.err;
  const BenchSuite suite = load_suite(path("mine/nightly.json"));
  EXPECT_EQ(suite.name, "nightly");
  ASSERT_EQ(suite.instances.size(), 2u);
  EXPECT_EQ(suite.tasks.size(), 2u * 4u);  // heuristic with two seeds, two baselines
  const std::string text = read_text(path("mine/nightly.json"));
  EXPECT_NE(text.find("\"LIN-12A.json\""), std::string::npos) << text;  // beside the suite: relative
  EXPECT_NE(text.find(far), std::string::npos) << text;                  // elsewhere: absolute

  const auto again = run("bench init " + quote(path("mine/nightly.json")));
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
  EXPECT_EQ(read_text(path("mine/nightly.json")), text);

  // Without instances: two generated ones, and the suite runs as it is.
  ASSERT_EQ(run("bench init " + quote(path("gen.json"))).code, 0);
  const auto list = run("bench --suite " + quote(path("gen.json")) + " --list");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_NE(list.out.find("2 instances, 3 methods, 8 tasks"), std::string::npos) << list.out;
}

TEST_F(BenchTools, PruneKeepsTheNewestRunsOfEachSuiteAndWhatIsRunning) {
  const std::string file = path("prune.db");
  std::vector<std::int64_t> ids;
  {
    BenchHistory db(file, true);
    for (int k = 0; k < 7; ++k) {
      RunRecord r;
      r.suite = k < 5 ? "a" : "b";
      r.commit = "c0ffee";
      r.started_at = utc_now();
      r.state = k == 0 ? "running" : "complete";  // the oldest is still being written
      ids.push_back(db.begin_run(r));
      TaskRecord t;
      t.run_id = ids.back();
      t.instance = "i";
      t.method = "m";
      t.key = "i|m";
      t.status = "optimal";
      t.energy = 1.0;
      t.result_json = std::string(20000, ' ') + "{}";  // room for VACUUM to give back
      db.record_task(t);
    }
  }
  const auto before = std::filesystem::file_size(file);
  const auto r = run("bench prune --db " + quote(file) + " --keep 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("removed 2 runs"), std::string::npos) << r.out;
  const BenchHistory db(file, false);
  std::vector<std::int64_t> kept;
  for (const auto& run : db.runs()) kept.push_back(run.id);
  EXPECT_EQ(kept, (std::vector<std::int64_t>{ids[0], ids[3], ids[4], ids[5], ids[6]}));
  EXPECT_TRUE(db.tasks(ids[1]).empty());
  EXPECT_EQ(db.tasks(ids[3]).size(), 1u);
  EXPECT_LT(std::filesystem::file_size(file), before);
  EXPECT_EQ(build_history(db, "a").runs.size(), 3u);  // a report still reads it

  EXPECT_EQ(run("bench prune --db " + quote(file) + " --keep 0").code, 2);
  const auto typo = run("bench prune --db " + quote(file) + " --keep 1 --suite aa");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("it has: 'a', 'b'"), std::string::npos) << typo.err;
  EXPECT_EQ(run("bench prune --db " + quote(path("absent.db")) + " --keep 1").code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("absent.db")));
}

// The nightly script resumes a run its own build left cut (only the missing task runs)
// and starts a new run when the cut run is another build's; both nights write the dashboard.
TEST_F(BenchTools, NightlyScriptResumesItsBuildsCutRunAndStartsAfreshOtherwise) {
  const std::string suite_file =
      write("tiny.json", R"({"name": "tiny", "time_limit_s": 30, "instances": [{"file": ")" +
                             std::string(MULTIGOAL_INSTANCES_DIR) + R"(/LIN-12A.json"}], "methods": [
      {"name": "paper-order", "command": ["solve", "--order", "reference:paper-multistart"]},
      {"name": "nearest", "command": ["baseline", "--method", "nearest"]}]})");
  const BenchSuite suite = load_suite(suite_file);
  ASSERT_EQ(suite.tasks.size(), 2u);
  const std::string file = path("nightly.db");
  auto cut_run = [&](const std::string& commit) {
    BenchHistory db(file, true);
    RunRecord r;
    r.suite = suite.name;
    r.suite_file = suite_file;
    r.suite_hash = suite.hash;
    r.commit = commit;
    r.started_at = utc_now();
    r.state = "interrupted";
    r.tasks_total = 2;
    const std::int64_t id = db.begin_run(r);
    TaskRecord t;
    t.run_id = id;
    t.key = suite.tasks[0].key;
    t.instance = "LIN-12A";
    t.method = "paper-order";
    t.status = "optimal";
    t.energy = 1.364627;
    db.record_task(t);
    return id;
  };
  auto nightly = [&](const std::string& tag) {
    const std::string script = std::string(MULTIGOAL_TESTS_DIR) + "/../reports/bench/nightly.sh";
    const std::string err = path(tag + ".err");
    const int status = std::system(("bash " + quote(script) + " " + quote(MULTIGOAL_BINARY) + " " + quote(suite_file) +
                                    " " + quote(file) + " " + quote(path(tag)) + " --time-repeats 1 >" +
                                    quote(path(tag + ".out")) + " 2>" + quote(err))
                                       .c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(err));
  };

  const std::int64_t first = cut_run(describe_commit());
  const auto [rc1, err1] = nightly("night1");
  ASSERT_EQ(rc1, 0) << err1;
  EXPECT_NE(err1.find("1 recorded before, 1 to run"), std::string::npos) << err1;
  {
    const BenchHistory db(file, false);
    ASSERT_EQ(db.runs().size(), 1u);
    EXPECT_EQ(db.runs()[0].id, first);
    EXPECT_EQ(db.runs()[0].state, "complete");
    EXPECT_EQ(db.tasks(first).size(), 2u);
  }
  EXPECT_TRUE(std::filesystem::exists(path("night1") + "/index.html"));

  const std::int64_t other = cut_run("0123456789abcdef0123456789abcdef01234567");
  const auto [rc2, err2] = nightly("night2");
  ASSERT_EQ(rc2, 0) << err2;
  EXPECT_NE(err2.find("starting a new run"), std::string::npos) << err2;
  const BenchHistory db(file, false);
  const std::vector<RunRecord> runs = db.runs();
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[1].id, other);
  EXPECT_EQ(runs[1].state, "interrupted");  // kept as it was
  EXPECT_EQ(runs[2].state, "complete");
  EXPECT_EQ(db.tasks(runs[2].id).size(), 2u);
  EXPECT_NE(read_text(path("night2") + "/index.html").find("Benchmark history: suite tiny"), std::string::npos);
}

}  // namespace
