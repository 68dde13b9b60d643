// bench init (a starter suite) and bench prune (keeping a history small), as a user
// runs them.

#include <filesystem>

#include <gtest/gtest.h>

#include "bench_history.hpp"
#include "bench_suite.hpp"
#include "history_report.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
using test_support::quote;
using test_support::read_text;

class BenchTools : public test_support::ScratchFixture<BenchTools> {
 public:
  static constexpr const char* kScratchName = "bench-tools-test";
};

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
  EXPECT_EQ(run("bench prune --db " + quote(path("absent.db")) + " --keep 1").code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("absent.db")));
}

}  // namespace
