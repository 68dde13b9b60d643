// Robustness under bad input and faults:
//  - a seeded corruption test of the instance reader (truncation, byte flips, wrong types,
//    NaN/inf, huge numbers, duplicate ids, missing fields, ...): every corrupted file is
//    either a valid instance or an InputError with a message, never a crash or another
//    exception;
//  - every subcommand that reads an instance exits 2 with a message on bad instances;
//  - SIGINT/SIGTERM during `heuristic`, `paper` and `bench`: what was finished is written,
//    the process exits on its own;
//  - `bench` killed with SIGKILL part-way, then --resume: exactly one row per task.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/bench/bench_history.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;

using test_support::make_scratch;

// ---- the instance reader under corruption ----

// Every node of a JSON tree, as JSON pointers.
void collect_pointers(const json& j, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
  out.push_back(at);
  if (j.is_object())
    for (const auto& [key, value] : j.items()) collect_pointers(value, at / key, out);
  else if (j.is_array())
    for (std::size_t k = 0; k < j.size(); ++k) collect_pointers(j[k], at / k, out);
}

// A corrupted copy of `text` and what was done to it. `must_fail` when the corruption
// certainly makes the instance invalid (so the reader must refuse it).
struct Corruption {
  std::string text, what;
  bool must_fail = false;
};

Corruption corrupt(const std::string& text, SplitMix64& rng) {
  auto pick = [&rng](std::size_t n) { return static_cast<std::size_t>(rng.uniform() * n) % n; };
  json tree = json::parse(text);
  std::vector<json::json_pointer> nodes;
  collect_pointers(tree, json::json_pointer(), nodes);
  const json::json_pointer node = nodes[1 + pick(nodes.size() - 1)];  // never the root
  Corruption c;
  switch (pick(9)) {
    case 0: {
      const std::size_t at = pick(text.size() - 1);
      const bool cut_something = text.find_first_not_of(" \t\r\n", at) != std::string::npos;
      c = {text.substr(0, at), "truncated at byte " + std::to_string(at), cut_something};
      break;
    }
    case 1: {
      c.text = text;
      for (int k = 0, n = 1 + static_cast<int>(pick(5)); k < n; ++k)
        c.text[pick(c.text.size())] = static_cast<char>(pick(256));
      c.what = "bytes overwritten";
      break;
    }
    case 2: {
      const std::string junk = "{}[],:\"-+e.0123456789 \\ntrue null";
      c.text = text;
      c.text.insert(pick(c.text.size()), 1, junk[pick(junk.size())]);
      c.what = "a character inserted";
      break;
    }
    case 3: {
      const json replacements[] = {"text", nullptr, true, json::array(), json::object(), 1e308, -1e308, 5e-324,
                                   std::numeric_limits<std::uint64_t>::max(), -2147483649LL, json::array({1, 2, 3})};
      const json& r = replacements[pick(std::size(replacements))];
      tree[node] = r;
      c = {tree.dump(), node.to_string() + " replaced by " + r.dump()};
      break;
    }
    case 4: {
      const std::string key = node.back();
      const json::json_pointer parent = node.parent_pointer();
      if (!tree[parent].is_object()) return {tree.dump(), "unchanged"};
      tree[parent].erase(key);
      const bool required = parent.empty() ? (key == "start" || key == "goal" || key == "t_final" || key == "waypoints")
                                           : parent.parent_pointer().to_string() == "/waypoints";
      c = {tree.dump(), "key " + node.to_string() + " removed", required};
      break;
    }
    case 5: {  // a number spelled in a way JSON does not allow, or too large for a double
      const char* tokens[] = {"NaN", "Infinity", "-Infinity", "1e999", "-1e400", "nan", "0x10"};
      const char* token = tokens[pick(std::size(tokens))];
      c.text = text;
      const std::size_t at = c.text.find("\"t_final\"");
      const std::size_t value = c.text.find(':', at) + 1;
      c.text.replace(value, c.text.find_first_of(",}", value) - value, std::string(" ") + token);
      c.what = std::string("t_final spelled ") + token;
      c.must_fail = true;
      break;
    }
    case 6: {
      auto& w = tree["waypoints"];
      const std::size_t a = pick(w.size()), b = (a + 1 + pick(w.size() - 1)) % w.size();
      w[b]["id"] = w[a]["id"];
      c = {tree.dump(), "waypoint id repeated", true};
      break;
    }
    case 7: {
      auto& w = tree["waypoints"];
      json copy = w[pick(w.size())];
      copy["id"] = 1000;
      w.push_back(copy);
      c = {tree.dump(), "a waypoint duplicated (coincident points)", true};
      break;
    }
    default: {
      auto& w = tree["waypoints"];
      w[pick(w.size())]["x"] = 2.5;  // beyond l1 + l2 = 2 from the shoulder
      c = {tree.dump(), "a waypoint moved out of reach", true};
      break;
    }
  }
  return c;
}

TEST(Robustness, CorruptedInstanceFilesAreValidOrAClearInputErrorNeverACrash) {
  const fs::path scratch = make_scratch("corrupt");
  std::vector<std::string> originals;
  for (const char* name : {"LIN-12A", "LIN-18B", "LAT-18"})
    originals.push_back(test_support::read_text(kInstances + "/" + name + ".json"));
  SplitMix64 rng(20261215);
  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const Corruption c = corrupt(originals[trial % originals.size()], rng);
    const fs::path file = scratch / "corrupt.json";
    std::ofstream(file, std::ios::binary) << c.text;
    try {
      const Instance in = load_instance(file.string());
      // Accepted: it must really be valid (the reader's own rules, applied again).
      EXPECT_NO_THROW(instance_from_json(instance_to_json(in))) << "trial " << trial << ": " << c.what;
      EXPECT_FALSE(c.must_fail) << "trial " << trial << ": accepted although " << c.what;
      ++accepted;
    } catch (const InputError& e) {
      EXPECT_GT(std::string(e.what()).size(), 20u) << "trial " << trial << ": " << c.what;
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "trial " << trial << " (" << c.what << "): not an InputError: " << e.what();
    }
  }
  // Both outcomes happen, so the corruptions neither all miss nor all hit.
  std::printf("corrupted files: %d refused, %d still valid\n", refused, accepted);
  EXPECT_GT(refused, 500);
  EXPECT_GT(accepted, 50);
  fs::remove_all(scratch);
}

// ---- bad instances on the command line ----

TEST(Robustness, EverySubcommandReadingAnInstanceExitsTwoOnBadOnes) {
  const fs::path scratch = make_scratch("bad-instances");
  const json good = json::parse(test_support::read_text(kInstances + "/LIN-12A.json"));
  auto variant = [&](const std::string& name, const std::function<void(json&)>& change) {
    json j = good;
    change(j);
    std::ofstream(scratch / name) << j.dump();
    return (scratch / name).string();
  };
  std::vector<std::pair<std::string, std::string>> bad;  // file, a word the message must contain
  bad.emplace_back((scratch / "missing.json").string(), "missing.json");
  bad.emplace_back(scratch.string(), "directory");
  std::ofstream(scratch / "truncated.json") << good.dump().substr(0, 100);
  bad.emplace_back((scratch / "truncated.json").string(), "not valid JSON");
  bad.emplace_back(variant("type.json", [](json& j) { j["t_final"] = "4"; }), "t_final");
  bad.emplace_back(variant("reach.json", [](json& j) { j["waypoints"][3]["x"] = 3.0; }), "out of reach");
  bad.emplace_back(variant("dup.json", [](json& j) { j["waypoints"][1]["id"] = j["waypoints"][0]["id"]; }), "duplicate");
  bad.emplace_back(variant("empty.json", [](json& j) { j["waypoints"] = json::array(); }), "waypoints");
  bad.emplace_back(variant("nostart.json", [](json& j) { j.erase("start"); }), "start");
  const std::vector<std::string> commands = {"solve --order reference:paper-multistart", "heuristic",
                                             "baseline --method nearest", "bnb", "bonmin"};
  for (const auto& command : commands)
    for (const auto& [file, word] : bad) {
      const auto r = test_support::run_multigoal(scratch, command + " " + quote(file) + " --time-limit 5");
      EXPECT_EQ(r.code, 2) << command << " " << file << "\n" << r.err;
      EXPECT_NE(r.err.find(word), std::string::npos) << command << " " << file << "\n" << r.err;
    }
  // bench refuses a suite holding a bad instance before running anything.
  for (const auto& [file, word] : bad) {
    std::ofstream(scratch / "suite.json") << json{{"name", "bad"},
                                                  {"instances", {{{"file", file}}}},
                                                  {"methods", {{{"command", {"heuristic"}}}}}}
                                                 .dump();
    const auto r = test_support::run_multigoal(
        scratch, "bench --suite " + quote((scratch / "suite.json").string()) + " --db " + quote((scratch / "b.db").string()));
    EXPECT_EQ(r.code, 2) << file << "\n" << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << file << "\n" << r.err;
    EXPECT_NE(r.err.find("suite.instances[0]"), std::string::npos) << r.err;
  }
  fs::remove_all(scratch);
}

// ---- signals ----

// A multigoal process in the background, its stderr read through a pipe.
class Background {
 public:
  explicit Background(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> argv{MULTIGOAL_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 2);
      const int null_fd = ::open("/dev/null", O_WRONLY);
      ::dup2(null_fd, 1);
      ::close(fds[0]);
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    err_fd_ = fds[0];
  }
  ~Background() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (err_fd_ >= 0) ::close(err_fd_);
  }

  // Reads stderr until it holds `needle` (true) or timeout_s passed or it closed (false).
  bool wait_for(const std::string& needle, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (err_.find(needle) == std::string::npos) {
      if (std::chrono::steady_clock::now() > end || !read_some(100)) return false;
    }
    return true;
  }

  void signal(int sig) { ::kill(pid_, sig); }

  // Exit code, or -1 for a process still running after timeout_s (then killed: a hang),
  // or 128 + N for one killed by signal N.
  int wait_exit(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (read_some(100)) {
      if (std::chrono::steady_clock::now() > end) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        exited_ = true;
        return -1;
      }
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    exited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  const std::string& err() const { return err_; }

 private:
  // false once stderr is closed (the process ended).
  bool read_some(int timeout_ms) {
    pollfd p{err_fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return true;
    char buf[4096];
    const ssize_t n = ::read(err_fd_, buf, sizeof buf);
    if (n <= 0) return false;
    err_.append(buf, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int err_fd_ = -1;
  bool exited_ = false;
  std::string err_;
};

TEST(Robustness, InterruptedHeuristicWritesItsBestOrderSoFar) {
  const fs::path scratch = make_scratch("sigint-heuristic");
  const std::string out = (scratch / "best.json").string();
  const std::string instance = kInstances + "/LIN-18B.json";
  Background p({"heuristic", instance, "--paper-only", "--jobs", "1", "--out", out});
  ASSERT_TRUE(p.wait_for("NLP 1/", 120)) << p.err();
  p.signal(SIGINT);
  const int code = p.wait_exit(120);
  EXPECT_TRUE(code == 0 || code == 3) << "exit " << code << "\n" << p.err();
  const Result r = load_result(out);  // throws (and fails the test) when absent or broken
  EXPECT_LT(r.nlp_solves, 30) << "the run was cut short";
  if (has_solution(r.status)) {
    // The energy is that of its order: solve the order again, independently of the run.
    const Result again = solve_fixed_order(load_instance(instance), r.order, FixedOrderOptions{});
    ASSERT_TRUE(has_solution(again.status));
    EXPECT_NEAR(r.energy, again.energy, 1e-6 * again.energy);
  }
  fs::remove_all(scratch);
}

TEST(Robustness, TerminatedPaperRunWritesTheReportOfWhatFinished) {
  const fs::path scratch = make_scratch("sigterm-paper");
  const fs::path out = scratch / "paper";
  Background p({"paper", "--instances", kInstances, "--time-limit", "3", "--jobs", "1", "--no-plots", "--out",
                out.string()});
  ASSERT_TRUE(p.wait_for("[paper]   1/", 120)) << p.err();
  p.signal(SIGTERM);
  const int code = p.wait_exit(120);
  EXPECT_EQ(code, 0) << p.err();
  EXPECT_NE(p.err().find("interrupted"), std::string::npos) << p.err();
  int results = 0;
  for (const auto& e : fs::directory_iterator(out / "results"))
    if (e.path().extension() == ".json") {
      EXPECT_NO_THROW(load_result(e.path().string())) << e.path();
      ++results;
    }
  EXPECT_GE(results, 1);
  EXPECT_LT(results, 49) << "the run was cut short (7 instances x 7 runs)";
  EXPECT_TRUE(fs::exists(out / "index.html"));
  EXPECT_TRUE(fs::exists(out / "index.md"));
  fs::remove_all(scratch);
}

// A suite of `n` quick fixed-order solves on small generated lattices, and a slower
// last task (a heuristic) when `slow_last`.
std::string write_quick_suite(const fs::path& dir, int n, bool slow_last) {
  json instances = json::array();
  instances.push_back({{"generate", {{"family", "lattice"}, {"rows", 2}, {"cols", 3}, {"spacing", 0.15},
                                     {"noise", 0.005}}},
                       {"seeds", json::array()}});
  for (int s = 1; s <= n; ++s) instances[0]["seeds"].push_back(s);
  json methods = json::array({{{"name", "generator-order"}, {"command", {"solve", "--order", "reference:generator"}},
                               {"groups", {"lattice"}}}});
  if (slow_last) {
    instances.push_back({{"group", "paper"}, {"file", kInstances + "/LIN-18B.json"}});
    methods.push_back({{"name", "heuristic"}, {"command", {"heuristic", "--paper-only", "--jobs", "1", "--nlp-top", "6"}},
                       {"groups", {"paper"}}});
  }
  const fs::path file = dir / "quick.json";
  std::ofstream(file) << json{{"name", "quick"}, {"time_limit_s", 60}, {"instances", instances}, {"methods", methods}}.dump(1);
  return file.string();
}

// task key -> rows of that key, over every run of the history.
std::map<std::string, int> rows_per_key(const std::string& db) {
  std::map<std::string, int> rows;
  const BenchHistory history(db, false);
  for (const auto& run : history.runs())
    for (const auto& t : history.tasks(run.id)) ++rows[t.key];
  return rows;
}

TEST(Robustness, InterruptedBenchRecordsOnlyFinishedTasksAndResumeCompletesIt) {
  const fs::path scratch = make_scratch("sigint-bench");
  const std::string suite = write_quick_suite(scratch, 1, true);
  const std::string db = (scratch / "h.db").string();
  {
    Background p({"bench", "--suite", suite, "--db", db});
    ASSERT_TRUE(p.wait_for("[bench] 1/2", 120)) << p.err();  // the heuristic has just started
    p.signal(SIGINT);
    EXPECT_EQ(p.wait_exit(120), 3) << p.err();
  }
  auto rows = rows_per_key(db);
  EXPECT_EQ(rows.size(), 1u) << "only the finished task";
  {
    const BenchHistory history(db, false);
    ASSERT_EQ(history.runs().size(), 1u);
    EXPECT_EQ(history.runs()[0].state, "interrupted");
  }
  const auto resumed = test_support::run_multigoal(scratch, "bench --suite " + quote(suite) + " --db " + quote(db) + " --resume");
  EXPECT_EQ(resumed.code, 0) << resumed.err;
  rows = rows_per_key(db);
  EXPECT_EQ(rows.size(), 2u);
  for (const auto& [key, count] : rows) EXPECT_EQ(count, 1) << key;
  const BenchHistory history(db, false);
  ASSERT_EQ(history.runs().size(), 1u) << "--resume continues the run, it does not start another";
  EXPECT_EQ(history.runs()[0].state, "complete");
  fs::remove_all(scratch);
}

TEST(Robustness, BenchKilledWithSigkillThenResumedHasExactlyOneRowPerTask) {
  const fs::path scratch = make_scratch("sigkill-bench");
  const int tasks = 6;
  const std::string suite = write_quick_suite(scratch, tasks, false);
  const std::string db = (scratch / "h.db").string();
  {
    Background p({"bench", "--suite", suite, "--db", db});
    ASSERT_TRUE(p.wait_for("[bench] 2/6", 120)) << p.err();
    p.signal(SIGKILL);
    EXPECT_EQ(p.wait_exit(60), 128 + SIGKILL);
  }
  int before = 0;
  for (const auto& [key, count] : rows_per_key(db)) before += count;
  EXPECT_GE(before, 2);
  EXPECT_LT(before, tasks) << "killed part-way";
  const auto resumed = test_support::run_multigoal(scratch, "bench --suite " + quote(suite) + " --db " + quote(db) + " --resume");
  EXPECT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(std::to_string(before) + " recorded before, " + std::to_string(tasks - before) + " to run"),
            std::string::npos)
      << resumed.err;
  const auto rows = rows_per_key(db);
  EXPECT_EQ(static_cast<int>(rows.size()), tasks);
  for (const auto& [key, count] : rows) EXPECT_EQ(count, 1) << key;
  const BenchHistory history(db, false);
  ASSERT_EQ(history.runs().size(), 1u);
  EXPECT_EQ(history.runs()[0].state, "complete");
  fs::remove_all(scratch);
}

}  // namespace
