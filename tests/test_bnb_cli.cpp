// `multigoal bnb` as a user runs it: the time limit ends the run with a valid result
// file, SIGINT writes the best result so far, bad options exit 2 naming the option. A
// tree in parts as `bnb slurm` writes it, its array script run by hand (no Slurm): a
// first round stopped by a node limit leaves open leaves, a second round continues them,
// and the merge proves what one process proves.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "solve/result.hpp"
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
  test_support::remove_at_exit(dir);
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
  EXPECT_FALSE(file_fields(r)["incumbent_history"].empty());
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

// The array task I of a bnb slurm folder, run here as Slurm would run it.
int run_part(const fs::path& dir, int part) {
  const std::string command = "SLURM_ARRAY_TASK_ID=" + std::to_string(part) + " bash " +
                              quote((dir / "parts.sbatch").string()) + " > " +
                              quote((dir / "logs" / ("part-" + std::to_string(part) + ".log")).string()) + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int parts_of(const fs::path& dir) {
  return static_cast<int>(nlohmann::json::parse(read_text((dir / "tree.json").string())).at("parts").size());
}

TEST(BnbCommand, ATreeInPartsContinuedInASecondRoundProvesWhatOneProcessProves) {
  const fs::path dir = scratch_dir("parts");
  const std::string instance = (dir / "six.json").string();
  std::ofstream(instance) << instance_to_json(test_support::random_instance(5, 6, 2.0)).dump();
  const auto one = run_multigoal(dir, "bnb " + quote(instance) + " --subset-size 2 --jobs 2 --quiet --out " +
                                          quote((dir / "one.json").string()));
  ASSERT_EQ(one.code, 0) << one.err;
  const Result alone = load_result((dir / "one.json").string());
  ASSERT_EQ(alone.search, SearchOutcome::Complete);

  // Round 1: every part stops after one node.
  const fs::path first = dir / "round-1";
  const auto split = run_multigoal(dir, "bnb slurm " + quote(instance) + " --out " + quote(first.string()) +
                                            " --parts 3 --ramp-up-open 6 --subset-size 2 --time-limit 60 "
                                            "--node-limit 1 --jobs 1");
  ASSERT_EQ(split.code, 0) << split.err;
  ASSERT_EQ(parts_of(first), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(run_part(first, i), 0) << read_text((first / "logs/part-0.log").string());
  const auto merged = run_multigoal(dir, "bnb merge " + quote(first.string()));
  ASSERT_EQ(merged.code, 3) << merged.out << merged.err;  // open leaves left
  EXPECT_NE(merged.out.find("proven:        no"), std::string::npos) << merged.out;
  const nlohmann::json m1 = nlohmann::json::parse(read_text((first / "merge.json").string()));
  EXPECT_GT(m1.at("leaves").at("open").get<long>(), 0);

  // Other settings than round 1's are refused before anything is written.
  const auto other = run_multigoal(dir, "bnb slurm " + quote(instance) + " --out " + quote((dir / "x").string()) +
                                            " --continue " + quote(first.string()) +
                                            " --subset-size 2 --time-limit 60 --prune-tol 0.01 --jobs 1");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("other --segments"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(dir / "x"));

  // Round 2: the open leaves of round 1's merge are the parts.
  const fs::path second = dir / "round-2";
  const auto again = run_multigoal(dir, "bnb slurm " + quote(instance) + " --out " + quote(second.string()) +
                                            " --continue " + quote(first.string()) +
                                            " --parts 3 --subset-size 2 --time-limit 120 --jobs 1");
  ASSERT_EQ(again.code, 0) << again.err;
  const int parts = parts_of(second);
  ASSERT_GE(parts, 1);
  for (int i = 0; i < parts; ++i) EXPECT_EQ(run_part(second, i), 0);
  const auto proven = run_multigoal(dir, "bnb merge " + quote(second.string()));
  ASSERT_EQ(proven.code, 0) << proven.out << proven.err;
  const nlohmann::json m2 = nlohmann::json::parse(read_text((second / "merge.json").string()));
  EXPECT_TRUE(m2.at("proven").get<bool>());
  EXPECT_NEAR(m2.at("incumbent").at("energy").get<double>(), alone.energy, 1e-6 * alone.energy);
  EXPECT_NEAR(m2.at("tree").at("covered").get<double>(), 1.0, 1e-9);
  // The second round's count includes the first's.
  EXPECT_GT(m2.at("tree").at("nodes_so_far").get<long>(), m1.at("tree").at("nodes_so_far").get<long>());
  EXPECT_GT(m2.at("tree").at("cpu_time_s").get<double>(), m1.at("tree").at("cpu_time_s").get<double>());
}

}  // namespace
}  // namespace multigoal
