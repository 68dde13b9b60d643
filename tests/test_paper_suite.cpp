// The main job as data: instances/suites/paper.json says what `multigoal paper` runs,
// and `paper` applies its flags to it and runs it with the benchmark runner. The whole
// job takes minutes; here only its task list, and a run of a two-task suite.

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "baselines/order_baselines.hpp"
#include "heuristic/multistart.hpp"
#include "reports/bench/bench_suite.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;
using test_support::quote;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;

class PaperSuite : public test_support::ScratchFixture<PaperSuite> {
 public:
  static constexpr const char* kScratchName = "paper-suite-test";
};

bool has_words(const std::vector<std::string>& command, const std::vector<std::string>& words) {
  return std::search(command.begin(), command.end(), words.begin(), words.end()) != command.end();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The key's fields: instance|method|seed=S|COMMAND|limit=T.
std::vector<std::string> fields(const std::string& key) {
  std::vector<std::string> f;
  std::istringstream in(key);
  for (std::string part; std::getline(in, part, '|');) f.push_back(part);
  return f;
}

TEST(PaperSuiteFile, IsTheMainJobSevenInstancesTimesElevenMethods) {
  const BenchSuite suite = load_suite(kInstances + "/suites/paper.json");
  std::vector<std::string> instances;
  for (const auto& s : suite.instances) instances.push_back(s.name);
  EXPECT_EQ(instances, (std::vector<std::string>{"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12",
                                                 "LAT-18"}));

  // Named as the report labels their results, in the order the main job always ran them.
  std::vector<std::string> names;
  std::map<std::string, const SuiteMethod*> by_name;
  for (const auto& m : suite.methods) {
    names.push_back(m.name);
    by_name[m.name] = &m;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"multistart", "multistart+ls", "fixed-order reference:paper-multistart",
                                             "fixed-order reference:paper-bonmin", "baseline:shortest-path",
                                             "baseline:min-turn", "baseline:nearest", "baseline:random", "bnb",
                                             "bnb+multistart", "bonmin"}));
  ASSERT_EQ(suite.tasks.size(), 77u);
  std::set<std::pair<int, int>> pairs;
  for (const auto& t : suite.tasks) EXPECT_TRUE(pairs.insert({t.instance, t.method}).second) << t.key;

  auto method = [&](const std::string& name) -> const SuiteMethod& { return *by_name.at(name); };
  // The seeds are the methods' defaults, so that the suite gives what the defaults gave.
  const std::vector<std::uint64_t> heuristic_seed{MultistartOptions{}.candidates.seed};
  EXPECT_EQ(method("multistart").command, (std::vector<std::string>{"heuristic", "--paper-only", "--jobs", "1"}));
  EXPECT_EQ(method("multistart").seeds, heuristic_seed);
  const SuiteMethod& ls = method("multistart+ls");
  EXPECT_TRUE(has_words(ls.command, {"heuristic", "--improve"}));
  EXPECT_TRUE(has_words(ls.command, {"--improve-time", "20"}));  // min(20 s, the 60 s limit), as always
  EXPECT_EQ(ls.seeds, heuristic_seed);
  for (const char* ref : {"paper-multistart", "paper-bonmin"})
    EXPECT_EQ(method(std::string("fixed-order reference:") + ref).command,
              (std::vector<std::string>{"solve", "--order", std::string("reference:") + ref}));
  for (const char* b : {"shortest-path", "min-turn", "nearest"})
    EXPECT_EQ(method(std::string("baseline:") + b).command, (std::vector<std::string>{"baseline", "--method", b}));
  const SuiteMethod& random = method("baseline:random");
  EXPECT_TRUE(has_words(random.command, {"--method", "random"}));
  EXPECT_TRUE(has_words(random.command, {"--count", std::to_string(BaselineOptions{}.count)}));
  EXPECT_EQ(random.seeds, (std::vector<std::uint64_t>{BaselineOptions{}.seed}));
  EXPECT_TRUE(has_words(method("bnb+multistart").command, {"--incumbent", "multistart"}));
  EXPECT_TRUE(has_words(method("bonmin").command, {"--heuristics", "none"}));
  EXPECT_TRUE(has_words(method("bonmin").command, {"--quiet"}));  // no Bonmin log

  // The suite's limits are paper's defaults: --minlp-time-limit 30 s, --time-limit 60 s.
  for (const auto& m : suite.methods) {
    const bool minlp = m.command.front() == "bnb" || m.command.front() == "bonmin";
    EXPECT_EQ(m.time_limit_s, minlp ? 30.0 : 60.0) << m.name;
  }
  // Every method with worker processes has a --jobs for paper to set.
  for (const char* name : {"multistart", "multistart+ls", "baseline:random", "bnb", "bnb+multistart"})
    EXPECT_TRUE(std::find(method(name).command.begin(), method(name).command.end(), "--jobs") !=
                method(name).command.end())
        << name;
}

TEST_F(PaperSuite, FlagsReachEveryTask) {
  const auto r = run("paper --instances " + quote(kInstances) +
                     " --list --jobs 3 --time-limit 7 --minlp-time-limit 5");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 78u) << r.out;
  EXPECT_NE(lines.back().find("77 tasks"), std::string::npos) << lines.back();
  int with_jobs = 0;
  for (std::size_t k = 0; k + 1 < lines.size(); ++k) {
    const std::vector<std::string> f = fields(lines[k]);
    ASSERT_EQ(f.size(), 5u) << lines[k];
    const bool minlp = f[3].rfind("bnb", 0) == 0 || f[3].rfind("bonmin", 0) == 0;
    EXPECT_EQ(f[4], minlp ? "limit=5" : "limit=7") << lines[k];
    if (f[3].find("--jobs") != std::string::npos) {
      EXPECT_NE(f[3].find("--jobs 3"), std::string::npos) << lines[k];
      ++with_jobs;
    }
  }
  EXPECT_EQ(with_jobs, 5 * 7);  // multistart, multistart+ls, random, bnb, bnb+multistart

  // Without the flags, the suite's own limits.
  const auto d = run("paper --instances " + quote(kInstances) + " --list");
  ASSERT_EQ(d.code, 0) << d.err;
  for (const std::string& line : lines_of(d.out)) {
    const std::vector<std::string> f = fields(line);
    if (f.size() != 5) continue;
    const bool minlp = f[3].rfind("bnb", 0) == 0 || f[3].rfind("bonmin", 0) == 0;
    EXPECT_EQ(f[4], minlp ? "limit=30" : "limit=60") << line;
  }
}

TEST_F(PaperSuite, MissingSuiteIsRefusedSayingWhere) {
  const auto r = run("paper --instances " + quote(path("nowhere")) + " --list");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("suites/paper.json"), std::string::npos) << r.err;
}

// A real run, small: one quick solve and one refused task. The refusal is a note, the
// result lands in OUT/results/, the run in OUT/history.db, the report beside them.
TEST_F(PaperSuite, RunsASuiteIntoHistoryResultsAndReport) {
  const nlohmann::json suite = {
      {"name", "paper-tiny"},
      {"instances", {{{"file", kInstances + "/LIN-12A.json"}}}},
      {"methods",
       {{{"name", "fixed-order reference:paper-multistart"},
         {"command", {"solve", "--order", "reference:paper-multistart"}}},
        {{"name", "baseline:exhaustive"}, {"command", {"baseline", "--method", "exhaustive"}}}}}};
  const std::string file = write("tiny.json", suite.dump());
  const fs::path out = path("out");
  fs::create_directories(out / "results");
  write("out/results/stale.json", "{}");  // an earlier run's: must not enter the report
  const auto r = run("paper --suite " + quote(file) + " --no-plots --jobs 1 --out " + quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("[paper]   1/2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;  // exhaustive refuses 12 waypoints
  EXPECT_TRUE(fs::exists(out / "history.db"));
  EXPECT_FALSE(fs::exists(out / "results" / "stale.json"));
  EXPECT_TRUE(fs::exists(out / "results" / "LIN-12A--fixed-order_reference_paper-multistart.json"));
  const std::string csv = test_support::read_text(out / "results.csv");
  EXPECT_NE(csv.find("LIN-12A,fixed-order reference:paper-multistart,optimal,1.36462"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(out / "index.html"));
  EXPECT_TRUE(fs::exists(out / "index.md"));
}

}  // namespace
