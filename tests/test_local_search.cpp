// Order improvement by local search (heuristic/local_search.hpp): it never returns an
// order worse than where it started; on 6-waypoint random instances the multi-start
// plus local search reaches the best of all 720 orders (each solved by the fixed-order
// optimiser in worker processes) within 0.5%; from a poor start it improves, and every
// recorded improvement is a real, decreasing energy; the same seed gives the same search
// for 1 and 2 workers; the result follows the result contract (docs/formats.md) and passes the
// independent replay; the command line validates its options, keeps --paper-only
// faithful and writes the best so far on SIGINT.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "heuristic/local_search.hpp"
#include "heuristic/multistart.hpp"
#include "heuristic/order_moves.hpp"
#include "heuristic/surrogate_search.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "solve/verify.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;
using test_support::random_instance;
using test_support::read_text;

double seconds_since(std::chrono::steady_clock::time_point began) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
}

FixedOrderOptions quick_solve() {
  FixedOrderOptions o;
  o.samples = 2001;
  return o;
}

MultistartOptions small_multistart(int nlp_top) {
  MultistartOptions o;
  o.nlp_top = nlp_top;
  o.jobs = 2;
  o.solve = quick_solve();
  return o;
}

LocalSearchOptions search_options(int jobs) {
  LocalSearchOptions o;
  o.jobs = jobs;
  o.time_limit_s = 0.0;  // stop by the search's own rules: the same for any machine
  o.solve = quick_solve();
  return o;
}

// A "multi-start result" holding one given order, so that the search can start from an
// order of the test's choosing.
Result start_at(const Instance& in, const std::vector<int>& order, const FixedOrderOptions& solve = quick_solve()) {
  Result r = solve_fixed_order(in, order, solve);
  r.method = "multistart";
  auto report = std::make_shared<MultistartReport>();
  CandidateRecord c;
  c.rank = 1;
  c.order = order;
  c.status = r.status;
  c.energy = r.energy;
  report->candidates.push_back(c);
  r.report = std::move(report);
  return r;
}

// The lowest energy over all orders of the instance, each solved from the spline guess
// in worker processes.
struct Exhaustive {
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_order;
  int solved = 0;
  double seconds = 0.0;
};

Exhaustive exhaustive(const Instance& in, int segments) {
  const auto began = std::chrono::steady_clock::now();
  FixedOrderOptions o;
  o.segments = segments;
  o.samples = 2;
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  std::sort(order.begin(), order.end());
  std::vector<json> tasks;
  do tasks.push_back({{"order", order}});
  while (std::next_permutation(order.begin(), order.end()));
  WorkerPool pool(2, [&in, o](const json& task) -> json {
    const Result r = solve_fixed_order(in, task.at("order").get<std::vector<int>>(), o);
    return {{"solved", has_solution(r.status)}, {"energy", has_solution(r.status) ? r.energy : 0.0}};
  });
  Exhaustive e;
  const auto outcomes = pool.run_all(tasks, 60.0);
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].ok || !outcomes[i].reply.value("solved", false)) continue;
    ++e.solved;
    const double energy = outcomes[i].reply["energy"].get<double>();
    if (energy < e.best) {
      e.best = energy;
      e.best_order = tasks[i]["order"].get<std::vector<int>>();
    }
  }
  e.seconds = seconds_since(began);
  return e;
}

std::string format_order(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

// Seed 7 is also the 6-waypoint instance of test_multistart. One seed only, and S = 2
// for every solve of this comparison (exhaustive and heuristic alike): the 720 solves
// are still the most this suite can spend on one comparison (~15 s of CPU).
constexpr int kExhaustiveSegments = 2;
const Instance& six_waypoints() {
  static const Instance in = random_instance(7, 6);
  return in;
}
const Exhaustive& six_waypoints_exhaustive() {
  static const Exhaustive e = exhaustive(six_waypoints(), kExhaustiveSegments);
  return e;
}

TEST(LocalSearch, ReachesTheBestOfAll720OrdersOnSixWaypoints) {
  const Instance& in = six_waypoints();
  const Exhaustive& e = six_waypoints_exhaustive();
  ASSERT_GT(e.solved, 700) << "most orders must solve for the comparison to mean anything";
  const auto began = std::chrono::steady_clock::now();
  MultistartOptions mo = small_multistart(4);
  mo.solve.segments = kExhaustiveSegments;
  const Result ms = run_multistart(in, mo);
  ASSERT_TRUE(has_solution(ms.status));
  LocalSearchOptions lo = search_options(2);
  lo.solve.segments = kExhaustiveSegments;
  const Result r = improve_multistart(in, ms, lo);
  ASSERT_TRUE(has_solution(r.status));
  const double gap = (r.energy - e.best) / e.best;
  std::printf("[ measured ] %s: all 720 orders %.6f (%s, %d solved, %.1f s); multistart (4 NLPs) %.6f; "
              "+ local search %.6f (%s), gap %.3f%%, %d NLP solves, %d surrogate, %.1f s\n",
              in.name.c_str(), e.best, format_order(e.best_order).c_str(), e.solved, e.seconds, ms.energy, r.energy,
              format_order(r.order).c_str(), 100 * gap, r.nlp_solves, file_fields(r)["surrogate_evaluations"].get<int>(),
              seconds_since(began));
  EXPECT_LE(gap, 5e-3);
  EXPECT_LE(r.energy, ms.energy);
}

TEST(LocalSearch, FromAPoorStartItImprovesAndRecordsRealImprovements) {
  const Instance in = random_instance(12, 7);
  // The identity order of random points is a zig-zag: a poor start.
  std::vector<int> order(7);
  std::iota(order.begin(), order.end(), 1);
  const Result start = start_at(in, order);
  ASSERT_TRUE(has_solution(start.status));
  LocalSearchOptions o = search_options(2);
  o.restarts = 0;  // descent only, to stay quick
  const Result r = improve_multistart(in, start, o);
  ASSERT_TRUE(has_solution(r.status));
  EXPECT_EQ(r.method, "multistart+ls");
  EXPECT_LT(r.energy, start.energy * 0.999) << "no improvement from a zig-zag order";
  const json imp = file_fields(r)["improvements"];
  ASSERT_FALSE(imp.empty());
  double previous = start.energy, previous_time = 0.0;
  for (const json& i : imp) {
    EXPECT_LT(i["energy"].get<double>(), previous);
    EXPECT_GE(i["time_s"].get<double>(), previous_time);
    EXPECT_FALSE(i["move"].get<std::string>().empty());
    previous = i["energy"].get<double>();
    previous_time = i["time_s"].get<double>();
  }
  EXPECT_EQ(imp.back()["energy"].get<double>(), r.energy);
  EXPECT_EQ(imp.back()["order"].get<std::vector<int>>(), r.order);
  // The returned order's energy is what a separate solve of it says (cold from the
  // spline guess it may end in another local optimum, so only never below by much).
  const Result again = solve_fixed_order(in, r.order, quick_solve());
  ASSERT_TRUE(has_solution(again.status));
  EXPECT_LE(r.energy, again.energy * (1 + 1e-6));
  // The trajectory is the improved order's: the independent replay passes.
  const VerifyReport v = verify_result(r, VerifyOptions{});
  EXPECT_TRUE(v.passed) << (v.failures.empty() ? "" : v.failures[0]);
  EXPECT_EQ(file_fields(r)["paper_faithful"]["energy"].get<double>(), start.energy);
  EXPECT_EQ(file_fields(r)["paper_faithful"]["order"].get<std::vector<int>>(), order);
  EXPECT_EQ(r.nlp_solves, start.nlp_solves + file_fields(r)["local_search"]["nlp_solves"].get<int>());
  std::printf("[ measured ] %s from 1..7: %.6f -> %.6f in %zu improvements, %d NLP solves, %d surrogate\n",
              in.name.c_str(), start.energy, r.energy, imp.size(), r.nlp_solves,
              file_fields(r)["surrogate_evaluations"].get<int>());
}

// Every initial guess drives the same kind of search; from the zig-zag start each finds
// an order at least 10x cheaper, and where they end in the same order they agree on its
// energy.
TEST(LocalSearch, EveryInitialGuessImproves) {
  const Instance in = random_instance(12, 7);
  std::vector<int> order(7);
  std::iota(order.begin(), order.end(), 1);
  const Result start = start_at(in, order);
  ASSERT_TRUE(has_solution(start.status));
  std::vector<Result> results;
  for (InitialGuess guess : {InitialGuess::Surrogate, InitialGuess::Warm, InitialGuess::Spline}) {
    LocalSearchOptions o = search_options(2);
    o.restarts = 0;
    o.surrogate_searches = 0;
    o.guess = guess;
    results.push_back(improve_multistart(in, start, o));
    ASSERT_TRUE(has_solution(results.back().status)) << to_string(guess);
    EXPECT_LT(results.back().energy, 0.1 * start.energy) << to_string(guess);
    std::printf("[ measured ] guess %s: %.6f, %d NLP solves\n", to_string(guess), results.back().energy,
                file_fields(results.back())["local_search"]["nlp_solves"].get<int>());
  }
  for (const Result& r : results) {
    if (r.order == results[0].order) {
      EXPECT_NEAR(r.energy, results[0].energy, 1e-4 * results[0].energy);
    }
  }
}

TEST(LocalSearch, NeverReturnsAnOrderWorseThanItsStart) {
  // A start that is already a local optimum of every neighbourhood is returned as it is.
  const Instance& in = six_waypoints();
  const Exhaustive& e = six_waypoints_exhaustive();  // the best order: no neighbour is better
  FixedOrderOptions solve = quick_solve();
  solve.segments = kExhaustiveSegments;
  const Result start = start_at(in, e.best_order, solve);
  LocalSearchOptions o = search_options(2);
  o.solve = solve;
  o.restarts = 0;
  const Result r = improve_multistart(in, start, o);
  ASSERT_TRUE(has_solution(r.status));
  EXPECT_LE(r.energy, start.energy);
  if (r.order == start.order) {
    EXPECT_EQ(r.energy, start.energy);
  }
  EXPECT_EQ(r.trajectory.size(), start.trajectory.size());
}

TEST(LocalSearch, SameSeedSameSearchForOneAndTwoWorkers) {
  const Instance in = random_instance(31, 6);
  std::vector<int> order = {6, 5, 4, 3, 2, 1};
  const Result start = start_at(in, order);
  ASSERT_TRUE(has_solution(start.status));
  LocalSearchOptions o = search_options(1);
  o.restarts = 1;
  o.max_neighbours = 12;  // keeps the test short; the decision rule is what is tested
  const Result one = improve_multistart(in, start, o);
  o.jobs = 2;
  const Result two = improve_multistart(in, start, o);
  EXPECT_EQ(one.order, two.order);
  EXPECT_EQ(one.energy, two.energy);
  const json a = file_fields(one)["improvements"], b = file_fields(two)["improvements"];
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["order"], b[i]["order"]);
    EXPECT_EQ(a[i]["energy"], b[i]["energy"]);
    EXPECT_EQ(a[i]["move"], b[i]["move"]);
  }
  EXPECT_EQ(file_fields(one)["local_search"]["orders_solved"], file_fields(two)["local_search"]["orders_solved"]);
  EXPECT_EQ(file_fields(one)["local_search"]["steps"], file_fields(two)["local_search"]["steps"]);
}

// A budget of NLP solves ends the search at the same point whatever the number of
// workers (and the load): the batches are cut to what is left of it.
TEST(LocalSearch, ABudgetOfSolvesEndsTheSearchTheSameForOneAndTwoWorkers) {
  const Instance in = random_instance(31, 6);
  const Result start = start_at(in, {6, 5, 4, 3, 2, 1});
  ASSERT_TRUE(has_solution(start.status));
  LocalSearchOptions o = search_options(1);
  o.restarts = 1000;  // far more than the budget allows: the budget must end it
  o.max_neighbours = 12;
  o.max_solves = 25;
  const Result one = improve_multistart(in, start, o);
  o.jobs = 2;
  const Result two = improve_multistart(in, start, o);
  for (const Result* r : {&one, &two}) {
    EXPECT_EQ(r->search, SearchOutcome::SolveLimit);
    EXPECT_EQ(file_fields(*r)["local_search"]["stop_reason"], "solve_limit");
    EXPECT_LE(file_fields(*r)["local_search"]["nlp_solves"].get<int>(), 25);
    EXPECT_GE(file_fields(*r)["local_search"]["nlp_solves"].get<int>(), 20);  // only failed solves are missing
    ASSERT_TRUE(has_solution(r->status));
    EXPECT_LE(r->energy, start.energy);
  }
  EXPECT_EQ(one.order, two.order);
  EXPECT_EQ(one.energy, two.energy);
  EXPECT_EQ(file_fields(one)["local_search"]["orders_solved"], file_fields(two)["local_search"]["orders_solved"]);

  // A budget the search does not reach changes nothing: it ends by its own rule.
  o.restarts = 1;
  o.max_solves = 0;
  const Result free = improve_multistart(in, start, o);
  o.max_solves = 100000;
  const Result roomy = improve_multistart(in, start, o);
  EXPECT_EQ(free.search, SearchOutcome::Complete);
  EXPECT_EQ(roomy.search, SearchOutcome::Complete);
  EXPECT_EQ(free.order, roomy.order);
  EXPECT_EQ(free.energy, roomy.energy);
  EXPECT_EQ(file_fields(free)["local_search"]["nlp_solves"], file_fields(roomy)["local_search"]["nlp_solves"]);
}

TEST(LocalSearch, ATimeLimitEndsTheSearchWithAValidResult) {
  const Instance in = random_instance(5, 9, 3.0);
  std::vector<int> order(9);
  std::iota(order.begin(), order.end(), 1);
  const Result start = start_at(in, order);
  ASSERT_TRUE(has_solution(start.status));
  LocalSearchOptions o = search_options(2);
  o.time_limit_s = 1.0;
  o.restarts = 1000;
  const auto began = std::chrono::steady_clock::now();
  const Result r = improve_multistart(in, start, o);
  const double took = seconds_since(began);
  std::printf("[ measured ] improve-time 1 s took %.2f s\n", took);
  EXPECT_EQ(file_fields(r)["local_search"]["stop_reason"], "time_limit");
  EXPECT_EQ(r.search, SearchOutcome::TimeLimit);
  ASSERT_TRUE(has_solution(r.status));
  EXPECT_LE(r.energy, start.energy);
}

TEST(LocalSearch, OptionsAreValidated) {
  const Instance in = random_instance(5, 5);
  auto rejects = [&](const LocalSearchOptions& o, const std::string& name) {
    try {
      o.validate(in);
      ADD_FAILURE() << "accepted, expected a complaint about " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  LocalSearchOptions o;
  o.starts = 0;
  rejects(o, "ls-starts");
  o = {};
  o.restarts = -1;
  rejects(o, "ls-restarts");
  o = {};
  o.max_solves = -1;
  rejects(o, "ls-max-solves");
  o = {};
  o.max_neighbours = -2;
  rejects(o, "ls-max-neighbours");
  o = {};
  o.time_limit_s = -1;
  rejects(o, "improve-time");
  o = {};
  o.neighbourhoods.max_run = 0;
  rejects(o, "max-run");
  o = {};
  o.surrogate_pool = -1;
  rejects(o, "ls-surrogate-pool");
  o = {};
  o.surrogate_searches = -1;
  rejects(o, "ls-surrogate-searches");
  o = {};
  o.surrogate_budget = -5;
  rejects(o, "ls-surrogate-budget");
  o = {};
  o.surrogate_restarts = -1;
  rejects(o, "ls-surrogate-restarts");
  o = {};
  o.surrogate_search_tolerance = 0.5;
  rejects(o, "ls-surrogate-search-tolerance");
  o = {};
  o.kick_candidates = 0;
  rejects(o, "ls-kick-candidates");
  o = {};
  o.batch = 0;
  rejects(o, "ls-batch");
}

// ---------------------------------------------------------------------------------------
// The command line.

class LocalSearchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("multigoal-test-ls-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string write_instance(const Instance& in) {
    const fs::path p = dir_ / (in.name + ".json");
    std::ofstream(p) << instance_to_json(in).dump(2);
    return p.string();
  }
  static fs::path dir_;
};
fs::path LocalSearchCli::dir_;

TEST_F(LocalSearchCli, ImprovedByDefaultPaperOnlyOnRequest) {
  const std::string instance = write_instance(random_instance(5, 5));
  const std::string out = (dir_ / "improved.json").string(), faithful = (dir_ / "faithful.json").string();
  const auto improved = test_support::run_multigoal(dir_, "heuristic " + quote(instance) + " --jobs 2 --nlp-top 3 --ls-restarts 3 --out " + quote(out));
  ASSERT_EQ(improved.code, 0) << improved.err;
  EXPECT_NE(improved.err.find("[improve]"), std::string::npos) << improved.err;
  const json j = json::parse(read_text(out));
  EXPECT_EQ(j["method"], "multistart+ls");
  for (const char* key : {"energy", "order", "nlp_solves", "wall_time_s"})
    EXPECT_TRUE(j["paper_faithful"].contains(key)) << key;
  EXPECT_TRUE(j["improvements"].is_array());
  EXPECT_TRUE(j["surrogate_evaluations"].is_number());
  EXPECT_LE(j["energy"].get<double>(), j["paper_faithful"]["energy"].get<double>());
  EXPECT_EQ(test_support::run_multigoal(dir_, "verify " + quote(out)).code, 0);

  const auto paper = test_support::run_multigoal(
      dir_, "heuristic " + quote(instance) + " --jobs 2 --nlp-top 3 --paper-only --quiet --out " + quote(faithful));
  ASSERT_EQ(paper.code, 0) << paper.err;
  const json p = json::parse(read_text(faithful));
  EXPECT_EQ(p["method"], "multistart");
  EXPECT_FALSE(p.contains("improvements"));
  EXPECT_EQ(p["energy"], j["paper_faithful"]["energy"]);
}

TEST_F(LocalSearchCli, BadOptionsExitTwoNamingTheOption) {
  const std::string instance = write_instance(random_instance(5, 5));
  const std::pair<const char*, const char*> cases[] = {
      {"--ls-max-run 4", "max-run"},
      {"--ls-neighbourhoods 2opt,3opt", "ls-neighbourhoods"},
      {"--ls-ranking best", "ls-ranking"},
      {"--ls-starts 0", "ls-starts"},
      {"--improve-share 1", "improve-share"},
      {"--improve-time -1", "improve-time"},
      {"--ls-surrogate-pool -1", "ls-surrogate-pool"},
      {"--ls-guess hot", "ls-guess"},
  };
  for (const auto& [args, name] : cases) {
    SCOPED_TRACE(args);
    const std::string out = (dir_ / "never-written.json").string();
    const auto r = test_support::run_multigoal(dir_, "heuristic " + quote(instance) + " " + args + " --out " + quote(out));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_LT(r.seconds, 5.0) << "checked before any solving";
  }
}

// LIN-18B with a two-candidate multi-start: the local search finds better orders within
// its first seconds; SIGINT after the first one must still write the best so far.
TEST_F(LocalSearchCli, InterruptWritesTheBestSoFar) {
  const std::string instance = std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-18B.json";
  const fs::path out = dir_ / "interrupted.json", err = dir_ / "interrupted.err";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    ::execl(MULTIGOAL_BINARY, MULTIGOAL_BINARY, "heuristic", instance.c_str(), "--jobs", "2", "--nlp-top", "2",
            "--improve-time", "120", "--out", out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto began = std::chrono::steady_clock::now();
  while (read_text(err).find("new best") == std::string::npos && seconds_since(began) < 90)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const auto signalled = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::printf("[ measured ] heuristic stopped %.2f s after SIGINT\n", seconds_since(signalled));
  const std::string log = read_text(err);
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  const Result r = load_result(out.string());
  const json file = read_json_file(out.string(), "result file");
  EXPECT_EQ(r.method, "multistart+ls");
  EXPECT_EQ(file["local_search"]["stop_reason"], "interrupted");
  EXPECT_EQ(r.search, SearchOutcome::Interrupted);
  ASSERT_TRUE(has_solution(r.status));
  ASSERT_FALSE(file["improvements"].empty()) << log;
  EXPECT_LT(r.energy, file["paper_faithful"]["energy"].get<double>());
  EXPECT_TRUE(verify_result(r, VerifyOptions{}).passed);
}

// The trend of a search's second half, by hand: a start at 10, improvements to 9 at 10 s
// and to 8 at 30 s of a 40-s search. The second half (from 20 s) began at 9 and ended at 8.
TEST(LocalSearchReport, RecentGainIsTheSecondHalfsGain) {
  LocalSearchReport report;
  report.paper_faithful.status = Status::Optimal;
  report.paper_faithful.energy = 10.0;
  report.stats.wall_time_s = 40.0;
  Improvement a, b;
  a.time_s = 10.0, a.energy = 9.0;
  b.time_s = 30.0, b.energy = 8.0;
  report.improvements = {a, b};
  const std::optional<RecentGain> g = report.recent_gain();
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->window_s, 20.0);
  EXPECT_DOUBLE_EQ(g->relative_gain, 1.0 / 9.0);
  EXPECT_NEAR(g->per_minute, 1.0 - std::pow(8.0 / 9.0, 3.0), 1e-15);  // three windows a minute
  // Nothing gained in the second half.
  report.improvements = {a};
  EXPECT_DOUBLE_EQ(report.recent_gain()->relative_gain, 0.0);
  // No start energy: no trend to give.
  report.paper_faithful.status = Status::NumericalFailure;
  EXPECT_FALSE(report.recent_gain());
}

// The surrogate-only search ends by its own rule, `restarts` kicks in a row without a gain,
// long before a budget it cannot spend; with more patience it follows the same draws
// further, so it spends more and ends no worse; the same seed gives the same search.
TEST(SurrogateSearch, EndsByItsOwnRuleBeforeTheBudget) {
  const Instance in = random_instance(5, 24, 8.0);
  std::vector<int> start;
  for (const auto& w : in.waypoints) start.push_back(w.id);
  constexpr int kBudget = 1000000;
  LocalSearchOptions o;
  o.restarts = 4;
  const SurrogateSearchResult few = surrogate_search(in, start, o, kBudget, 11, 0.0);
  const SurrogateSearchResult again = surrogate_search(in, start, o, kBudget, 11, 0.0);
  o.restarts = 16;
  const SurrogateSearchResult more = surrogate_search(in, start, o, kBudget, 11, 0.0);
  std::printf("[ measured ] 24 points: %d evaluations to %.6f with 4 kicks of patience, %d to %.6f with 16\n",
              few.evaluations, few.estimate, more.evaluations, more.estimate);
  EXPECT_LT(more.evaluations, kBudget);
  EXPECT_LT(few.evaluations, more.evaluations);
  EXPECT_LE(more.estimate, few.estimate);
  EXPECT_EQ(again.order, few.order);
  EXPECT_EQ(again.evaluations, few.evaluations);
  SurrogateOptions so = o.surrogate_options();
  EXPECT_LT(few.estimate, estimate_energy(in, start, so).energy) << "the search improved on its start";
  // Estimated from the durations it inherited, not from uniform ones: the same optimum to
  // the optimiser's tolerance.
  EXPECT_NEAR(few.estimate, estimate_energy(in, few.order, so).energy, 1e-6 * few.estimate)
      << "its estimate is its order's";
}

// A search its deadline ended says so (the local search then reports a time limit), one
// its own rule or its budget ended does not.
TEST(SurrogateSearch, SaysWhenItsDeadlineEndedIt) {
  const Instance in = random_instance(5, 24, 8.0);
  std::vector<int> start;
  for (const auto& w : in.waypoints) start.push_back(w.id);
  LocalSearchOptions o;
  o.restarts = 2;
  EXPECT_FALSE(surrogate_search(in, start, o, 1000000, 11, 0.0).out_of_time);
  EXPECT_FALSE(surrogate_search(in, start, o, 5, 11, 0.0).out_of_time);
  const SurrogateSearchResult late = surrogate_search(in, start, o, 1000000, 11, monotonic_seconds());
  EXPECT_TRUE(late.out_of_time);
  EXPECT_EQ(late.evaluations, 0);
  EXPECT_EQ(late.order, start);
}

// The ranking estimates stop at a looser tolerance: on random orders of 18 points they
// agree with the surrogate's own to 1e-5 relative, never above the starting point, in no
// more evaluations (fewer in all).
TEST(LocalSearchOptions, RankingEstimatesAgreeWithTheSurrogatesOwnInFewerEvaluations) {
  const Instance in = random_instance(21, 18, 8.0);
  LocalSearchOptions o;
  const SurrogateOptions exact = o.surrogate_options(), ranking = o.ranking_surrogate_options();
  EXPECT_EQ(ranking.relative_tolerance, o.ranking_tolerance);
  EXPECT_EQ(ranking.min_phase_duration, exact.min_phase_duration);
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  SplitMix64 rng(5);
  int exact_evaluations = 0, ranking_evaluations = 0;
  for (int k = 0; k < 8; ++k) {
    for (std::size_t i = order.size() - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<std::size_t>(rng.uniform() * (i + 1)) % (i + 1)]);
    const SurrogateEstimate a = estimate_energy(in, order, exact), b = estimate_energy(in, order, ranking);
    ASSERT_TRUE(has_solution(a.status));
    ASSERT_TRUE(has_solution(b.status));
    EXPECT_NEAR(b.energy, a.energy, 1e-5 * a.energy);
    EXPECT_LE(b.energy, b.uniform_energy);
    EXPECT_LE(b.evaluations, a.evaluations);
    exact_evaluations += a.evaluations;
    ranking_evaluations += b.evaluations;
  }
  std::printf("[ measured ] 8 random orders of 18 points: %d evaluations at 1e-10, %d at %g\n", exact_evaluations,
              ranking_evaluations, o.ranking_tolerance);
  EXPECT_LT(ranking_evaluations, exact_evaluations);
}

// Where they prescreen, the surrogate searches' full estimates stop at 1e-7 instead of the
// surrogate's own 1e-10: on random orders of 60 points they agree with those to 1e-6
// relative (the searches' min_improvement), in fewer evaluations. Below 40 waypoints
// nothing changes.
TEST(LocalSearchOptions, SurrogateSearchEstimatesAgreeWithTheSurrogatesOwnInFewerEvaluations) {
  const Instance in = random_instance(23, 60, 14.0);
  LocalSearchOptions o;
  const SurrogateOptions exact = o.surrogate_options(), search = o.surrogate_search_options(60);
  EXPECT_EQ(o.surrogate_search_options(18).relative_tolerance, exact.relative_tolerance);
  EXPECT_EQ(search.relative_tolerance, 1e-7);
  o.surrogate_search_tolerance = 1e-5;
  EXPECT_EQ(o.surrogate_search_options(18).relative_tolerance, 1e-5);
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  SplitMix64 rng(3);
  int exact_evaluations = 0, search_evaluations = 0;
  for (int k = 0; k < 4; ++k) {
    for (std::size_t i = order.size() - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<std::size_t>(rng.uniform() * (i + 1)) % (i + 1)]);
    const SurrogateEstimate a = estimate_energy(in, order, exact), b = estimate_energy(in, order, search);
    ASSERT_TRUE(has_solution(a.status));
    ASSERT_TRUE(has_solution(b.status));
    EXPECT_NEAR(b.energy, a.energy, 1e-6 * a.energy);
    exact_evaluations += a.evaluations;
    search_evaluations += b.evaluations;
  }
  std::printf("[ measured ] 4 random orders of 60 points: %d evaluations at 1e-10, %d at 1e-7\n", exact_evaluations,
              search_evaluations);
  EXPECT_LT(search_evaluations, exact_evaluations);
}

// The prescreen ranks a step's candidates by their windowed estimates, so it costs
// prescreened estimates beyond the budgeted full ones; without it none are made. Its screen
// leaves out the candidates the windowed estimate finds no better, so that the same
// patience spends fewer full estimates. (What it finds is measured on larger instances:
// docs/heuristic.md.)
TEST(SurrogateSearch, PrescreenScoresCandidatesBeyondTheBudgetedEstimates) {
  const Instance in = random_instance(5, 24, 8.0);
  std::vector<int> start;
  for (const auto& w : in.waypoints) start.push_back(w.id);
  LocalSearchOptions o;
  o.restarts = 4;
  o.surrogate_restarts = 4;
  o.surrogate_prescreen = 1;  // not above the pool: none
  const SurrogateSearchResult by_length = surrogate_search(in, start, o, 1000000, 11, 0.0);
  o.surrogate_prescreen = 150;
  const SurrogateSearchResult screened = surrogate_search(in, start, o, 1000000, 11, 0.0);
  const SurrogateSearchResult again = surrogate_search(in, start, o, 1000000, 11, 0.0);
  std::printf("[ measured ] 24 points: by path length %d estimates to %.6f; prescreened %d + %d estimates to %.6f\n",
              by_length.evaluations, by_length.estimate, screened.prescreened, screened.evaluations, screened.estimate);
  EXPECT_EQ(by_length.prescreened, 0);
  EXPECT_GT(screened.prescreened, screened.evaluations);
  EXPECT_LT(screened.evaluations, by_length.evaluations);
  EXPECT_EQ(again.order, screened.order);
  EXPECT_EQ(again.prescreened, screened.prescreened);
  // By default only from 40 waypoints.
  o.surrogate_prescreen = 0;
  EXPECT_EQ(o.resolved_surrogate_prescreen(18), 0);
  EXPECT_EQ(o.resolved_surrogate_prescreen(40), 150);
  // The searches' patience: their own when given, else the NLP search's, five times it
  // where the prescreen is on; the NLP perturbations then have a quarter of theirs.
  EXPECT_EQ(o.resolved_surrogate_restarts(40), 4);
  o.surrogate_restarts = 0;
  EXPECT_EQ(o.resolved_surrogate_restarts(18), 4);
  EXPECT_EQ(o.resolved_surrogate_restarts(40), 20);
  EXPECT_EQ(o.resolved_restarts(18), 4);
  EXPECT_EQ(o.resolved_restarts(40), 1);
  // Past 100 waypoints it grows: 5 (N + 100) / 200 times restarts.
  EXPECT_EQ(o.resolved_surrogate_restarts(100), 20);
  EXPECT_EQ(o.resolved_surrogate_restarts(200), 30);
  EXPECT_EQ(o.resolved_surrogate_restarts(500), 60);
  o.restarts = 100000;
  EXPECT_EQ(o.resolved_surrogate_restarts(40), 500000);
  EXPECT_EQ(o.resolved_restarts(40), 25000);
  o.restarts = 0;  // descent only, at every size
  EXPECT_EQ(o.resolved_restarts(40), 0);
  o.restarts = 100000;
  o.surrogate_prescreen = 150;
  // A budget caps the estimates, not the prescreen's single evaluations.
  const SurrogateSearchResult capped = surrogate_search(in, start, o, 50, 11, 0.0);
  EXPECT_EQ(capped.evaluations, 50);
  EXPECT_GT(capped.prescreened, 0);
}

// With the window cache a search reuses windows and scores again the neighbours near the
// current energy that it scored from kept windows; it is as reproducible as without, and
// without it none is reused. By default it is on from 100 waypoints.
TEST(SurrogateSearch, TheWindowCacheIsReusedAndReproducible) {
  const Instance in = random_instance(9, 40, 14.0);
  std::vector<int> start;
  for (const auto& w : in.waypoints) start.push_back(w.id);
  LocalSearchOptions o;
  EXPECT_FALSE(o.window_cache(40));
  EXPECT_TRUE(o.window_cache(100));
  o.surrogate_restarts = 3;
  o.window_cache_from = 40;
  ASSERT_TRUE(o.window_cache(40));
  const SurrogateSearchResult cached = surrogate_search(in, start, o, 1000000, 5, 0.0);
  const SurrogateSearchResult again = surrogate_search(in, start, o, 1000000, 5, 0.0);
  o.window_cache_from = 41;
  const SurrogateSearchResult plain = surrogate_search(in, start, o, 1000000, 5, 0.0);
  std::printf("[ measured ] 40 points: cached %d estimates, %d scored, %lld windows reused, %d scored again, "
              "to %.6f; without %d estimates, %d scored, to %.6f\n",
              cached.evaluations, cached.prescreened, cached.windows_reused, cached.rescored, cached.estimate,
              plain.evaluations, plain.prescreened, plain.estimate);
  EXPECT_GT(cached.windows_reused, cached.prescreened / 2);
  EXPECT_GT(cached.rescored, 0);
  EXPECT_EQ(again.order, cached.order);
  EXPECT_EQ(again.windows_reused, cached.windows_reused);
  EXPECT_EQ(plain.windows_reused, 0);
  EXPECT_EQ(plain.rescored, 0);
  // Each is a local optimum of the surrogate well below the start.
  const double start_estimate = estimate_energy(in, start, o.surrogate_options()).energy;
  EXPECT_LT(cached.estimate, 0.8 * start_estimate);
  EXPECT_LT(plain.estimate, 0.8 * start_estimate);
}

}  // namespace
}  // namespace multigoal
