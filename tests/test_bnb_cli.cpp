// `multigoal bnb` as a user runs it: the time limit ends the run with a valid result
// file, SIGINT writes the best result so far, bad options exit 2 naming the option.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "result.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

namespace fs = std::filesystem;
using test_support::quote;
using test_support::read_text;
using test_support::run_multigoal;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("multigoal-test-bnb-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const std::string kLin12 = std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json";

TEST(BnbCommand, TimeLimitWritesAValidResult) {
  const fs::path dir = scratch_dir("time");
  const fs::path out = dir / "bnb.json";
  const auto run = run_multigoal(dir, "bnb " + quote(kLin12) + " --time-limit 2 --jobs 1 --quiet --out " + quote(out.string()));
  std::printf("bnb --time-limit 2: command took %.2f s\n", run.seconds);
  ASSERT_TRUE(run.code == 0 || run.code == 3) << run.err;
  const Result r = load_result(out.string());
  EXPECT_EQ(r.method, "bnb");
  EXPECT_EQ(r.search, SearchOutcome::TimeLimit);
  EXPECT_LT(r.wall_time_s, 2.0 + 3.0);  // generous: the margin is reported above, not a target
  EXPECT_LT(run.seconds, 2.0 + 10.0);
  if (run.code == 0) {
    EXPECT_TRUE(has_solution(r.status));
    EXPECT_FALSE(r.trajectory.t.empty());
  } else {
    EXPECT_TRUE(r.order.empty());
  }
}

// A run stopped before any incumbent says so rather than printing a NaN gap.
TEST(BnbCommand, SummaryWithoutIncumbentPrintsNoNumberForTheGap) {
  const fs::path dir = scratch_dir("noinc");
  const fs::path out = dir / "bnb.json";
  const auto run = run_multigoal(dir, "bnb " + quote(kLin12) + " --incumbent none --time-limit 0.3 --jobs 1 --out " +
                                          quote(out.string()));
  ASSERT_TRUE(run.code == 0 || run.code == 3) << run.err;
  const Result r = load_result(out.string());
  EXPECT_EQ(run.out.find("nan"), std::string::npos) << run.out;
  if (r.order.empty())
    EXPECT_NE(run.out.find("gap none (no incumbent)"), std::string::npos) << run.out;
  else
    EXPECT_EQ(run.out.find("no incumbent"), std::string::npos) << run.out;
}

TEST(BnbCommand, InterruptWritesTheBestSoFar) {
  const fs::path dir = scratch_dir("sigint");
  const fs::path out = dir / "bnb.json", err = dir / "stderr";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    ::execl(MULTIGOAL_BINARY, MULTIGOAL_BINARY, "bnb", kLin12.c_str(), "--jobs", "2", "--log-interval", "0.5",
            "--out", out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Interrupt once the search has found an incumbent (or after 60 s, whichever first).
  const auto began = std::chrono::steady_clock::now();
  while (read_text(err).find("new incumbent") == std::string::npos &&
         std::chrono::steady_clock::now() - began < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const auto signalled = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  std::printf("bnb stopped %.2f s after SIGINT\n", stop_s);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(err);
  const std::string log = read_text(err);
  ASSERT_NE(log.find("new incumbent"), std::string::npos) << log;
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  const Result r = load_result(out.string());
  EXPECT_EQ(r.search, SearchOutcome::Interrupted);
  EXPECT_TRUE(has_solution(r.status));
  EXPECT_EQ(r.order.size(), 12u);
  EXPECT_FALSE(r.extra["incumbent_history"].empty());
}

TEST(BnbCommand, BadOptionsExitTwoNamingTheOption) {
  const fs::path dir = scratch_dir("bad");
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"--branching widest", "branching"},
      {"--node-selection random", "node-selection"},
      {"--incumbent oracle", "incumbent"},
      {"--time-limit -1", "time-limit"},
      {"--jobs 257", "jobs"},  // 0 is all cores, as for every method
      {"--node-limit -3", "node-limit"},
      {"--out /nonexistent-dir/x.json", "nonexistent-dir"},
  };
  for (const Case& c : cases) {
    const auto run = run_multigoal(dir, "bnb " + quote(kLin12) + " " + c.args);
    EXPECT_EQ(run.code, 2) << c.args << ": " << run.err;
    EXPECT_NE(run.err.find(c.expected), std::string::npos) << c.args << ": " << run.err;
  }
  const auto missing = run_multigoal(dir, "bnb " + quote((dir / "none.json").string()));
  EXPECT_EQ(missing.code, 2);
}

}  // namespace
}  // namespace multigoal
