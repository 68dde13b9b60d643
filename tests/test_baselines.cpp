// The ordering baselines (baselines/order_baselines.hpp): Held-Karp and the turning-angle
// dynamic programme against brute force over every order on small random point sets,
// their tie rule, nearest neighbour on a hand case, reproducible random permutations,
// the refusals, exhaustive enumeration against a loop of fixed-order solves, the random
// floor, a time limit and an interrupt, and the `baseline` command with `verify`.
//
// Geometric tests use points that need not be reachable (the orderings ignore the
// robot); tests that solve use small reachable instances (~0.05 s per solve).

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "baselines/order_baselines.hpp"
#include "heuristic/candidate_orders.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::quote;
using test_support::make_instance;
using test_support::random_instance;

namespace fs = std::filesystem;
using nlohmann::json;

double seconds_since(std::chrono::steady_clock::time_point began) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
}

std::string format_order(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

bool is_permutation_of_ids(const Instance& in, const std::vector<int>& order) {
  std::vector<int> a = order, b;
  for (const auto& w : in.waypoints) b.push_back(w.id);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  return a == b;
}

// n points uniform in the unit square, start and goal too; ids are a shuffled set of
// non-consecutive numbers listed in shuffled order, so that nothing relies on ids being
// 1..n or on the listing order.
Instance random_point_set(std::uint64_t seed, int n) {
  SplitMix64 rng(seed);
  Instance in;
  in.name = "points-" + std::to_string(n) + "-seed" + std::to_string(seed);
  in.start = {rng.uniform(), rng.uniform()};
  in.goal = {rng.uniform(), rng.uniform()};
  in.t_final = 2.0;
  std::vector<int> ids(n);
  for (int k = 0; k < n; ++k) ids[k] = 3 * k + 2;
  for (int k = n - 1; k > 0; --k) std::swap(ids[k], ids[rng.next() % (k + 1)]);
  for (int k = 0; k < n; ++k) in.waypoints.push_back({ids[k], {rng.uniform(), rng.uniform()}});
  return in;
}

struct BruteForce {
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> order;
};

// Every order, lexicographic; the first (lexicographically smallest) minimum is kept.
template <typename Cost>
BruteForce brute_force(const Instance& in, Cost cost) {
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  std::sort(order.begin(), order.end());
  BruteForce bf;
  do {
    const double c = cost(order);
    if (c < bf.best) {
      bf.best = c;
      bf.order = order;
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return bf;
}



template <typename F>
std::string message_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no exception";
}

// ---------------------------------------------------------------------------------------
// Held-Karp and the turning-angle DP against brute force.

TEST(OrderBaselines, HeldKarpEqualsBruteForce) {
  int cases = 0;
  for (int n = 1; n <= 8; ++n) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Instance in = random_point_set(1000 * n + seed, n);
      SCOPED_TRACE(in.name);
      const std::vector<int> hk = shortest_path_order(in);
      ASSERT_TRUE(is_permutation_of_ids(in, hk)) << format_order(hk);
      const BruteForce bf = brute_force(in, [&](const std::vector<int>& o) { return path_length(in, o); });
      EXPECT_NEAR(path_length(in, hk), bf.best, 1e-12);
      EXPECT_EQ(hk, bf.order);  // random points: no ties
      ++cases;
    }
  }
  EXPECT_GE(cases, 24);
}

TEST(OrderBaselines, MinTurnEqualsBruteForce) {
  int cases = 0;
  for (int n = 1; n <= 8; ++n) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Instance in = random_point_set(2000 * n + seed, n);
      SCOPED_TRACE(in.name);
      const std::vector<int> mt = min_turn_order(in, kDefaultMinTurnMemoryLimit);
      ASSERT_TRUE(is_permutation_of_ids(in, mt)) << format_order(mt);
      const BruteForce bf =
          brute_force(in, [&](const std::vector<int>& o) { return total_turning_angle(in, o); });
      EXPECT_NEAR(total_turning_angle(in, mt), bf.best, 1e-9 * (n + 1));
      EXPECT_EQ(mt, bf.order);
      ++cases;
    }
  }
  EXPECT_GE(cases, 24);
}

// On points with many exactly straight runs (a lattice, like the paper's LAT testbed)
// the DP's value still equals brute force.
TEST(OrderBaselines, MinTurnEqualsBruteForceOnALattice) {
  Instance in;
  in.name = "lattice-8";
  in.start = {-1.0, 0.0};
  in.goal = {4.0, 1.0};
  int id = 1;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) in.waypoints.push_back({id++, {double(x), double(y)}});
  const std::vector<int> mt = min_turn_order(in, kDefaultMinTurnMemoryLimit);
  const BruteForce bf = brute_force(in, [&](const std::vector<int>& o) { return total_turning_angle(in, o); });
  EXPECT_NEAR(total_turning_angle(in, mt), bf.best, 1e-8) << format_order(mt) << " vs " << format_order(bf.order);
  const std::vector<int> hk = shortest_path_order(in);
  const BruteForce bl = brute_force(in, [&](const std::vector<int>& o) { return path_length(in, o); });
  EXPECT_NEAR(path_length(in, hk), bl.best, 1e-12);
}

// A mirror-symmetric case: both orders are exactly as long and turn exactly as much; the
// smaller id goes first, however the waypoints are listed.
TEST(OrderBaselines, TiesGoToTheSmallerId) {
  for (bool listed_backwards : {false, true}) {
    Instance in;
    in.name = "mirror";
    in.start = {0.0, 0.0};
    in.goal = {2.0, 0.0};
    in.waypoints = {{7, {1.0, 1.0}}, {4, {1.0, -1.0}}};
    if (listed_backwards) std::swap(in.waypoints[0], in.waypoints[1]);
    EXPECT_EQ(shortest_path_order(in), (std::vector<int>{4, 7}));
    EXPECT_EQ(min_turn_order(in, kDefaultMinTurnMemoryLimit), (std::vector<int>{4, 7}));
  }
}

TEST(OrderBaselines, NearestNeighbourHandCase) {
  Instance in;
  in.name = "hand";
  in.start = {0.0, 0.0};
  in.goal = {5.0, 5.0};
  // From the start: 4 (0.5), then 2 (1.5 away), then 3 (1.5), then 1.
  in.waypoints = {{1, {3.0, 0.0}}, {2, {1.0, 0.0}}, {3, {1.0, 1.5}}, {4, {-0.5, 0.0}}};
  EXPECT_EQ(nearest_neighbour_order(in), (std::vector<int>{4, 2, 3, 1}));
  // A tie from the start: the smaller id first.
  Instance tie;
  tie.name = "tie";
  tie.start = {0.0, 0.0};
  tie.goal = {0.0, 3.0};
  tie.waypoints = {{5, {1.0, 0.0}}, {3, {-1.0, 0.0}}};
  EXPECT_EQ(nearest_neighbour_order(tie), (std::vector<int>{3, 5}));
}

TEST(OrderBaselines, RandomOrdersArePermutationsAndReproducible) {
  const Instance in = random_point_set(77, 8);
  const auto a = random_orders(in, 12345, 50);
  const auto b = random_orders(in, 12345, 50);
  ASSERT_EQ(a.size(), 50u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[0], random_order(in, 12345));
  for (const auto& o : a) EXPECT_TRUE(is_permutation_of_ids(in, o)) << format_order(o);
  EXPECT_NE(random_order(in, 12345), random_order(in, 12346));
  EXPECT_GT(std::set<std::vector<int>>(a.begin(), a.end()).size(), 45u);

  // Uniform: 6000 draws over the 6 orders of 3 ids, each within 5 sigma (~29) of 1000.
  const Instance three = random_point_set(78, 3);
  std::map<std::vector<int>, int> counts;
  for (const auto& o : random_orders(three, 99, 6000)) ++counts[o];
  EXPECT_EQ(counts.size(), 6u);
  for (const auto& [o, c] : counts) EXPECT_NEAR(c, 1000, 150) << format_order(o);
}

TEST(OrderBaselines, AllOrdersAreEveryPermutationOnce) {
  const Instance in = random_point_set(5, 5);
  const auto orders = all_orders(in);
  EXPECT_EQ(orders.size(), 120u);
  EXPECT_EQ(std::set<std::vector<int>>(orders.begin(), orders.end()).size(), 120u);
  EXPECT_TRUE(std::is_sorted(orders.begin(), orders.end()));
}

// ---------------------------------------------------------------------------------------
// Refusals.

TEST(OrderBaselines, RefusalsNameTheSizeAndTheLimit) {
  const Instance big = random_point_set(21, 21);
  std::string m = message_of([&] { shortest_path_order(big); });
  EXPECT_NE(m.find("Held-Karp"), std::string::npos) << m;
  EXPECT_NE(m.find("20"), std::string::npos) << m;
  EXPECT_NE(m.find("21"), std::string::npos) << m;

  const Instance nine = random_point_set(9, 9);
  m = message_of([&] { all_orders(nine); });
  EXPECT_NE(m.find("8 waypoints"), std::string::npos) << m;
  EXPECT_NE(m.find("has 9"), std::string::npos) << m;
  EXPECT_NE(m.find("362880"), std::string::npos) << m;

  const Instance six = random_point_set(6, 6);
  m = message_of([&] { min_turn_order(six, 1000); });
  EXPECT_NE(m.find("memory limit"), std::string::npos) << m;
  EXPECT_NE(m.find("6 waypoints"), std::string::npos) << m;
  EXPECT_NO_THROW(min_turn_order(six, static_cast<std::size_t>(min_turn_memory_estimate(6)) + 1));
  // The estimate of the paper's 18 waypoints: 18 * 19 * 2^16 doubles + 2^18 offsets.
  EXPECT_DOUBLE_EQ(min_turn_memory_estimate(18), 18.0 * 19 * 65536 * 8 + 262144.0 * 8);
  EXPECT_LT(min_turn_memory_estimate(21), double(kDefaultMinTurnMemoryLimit));
  EXPECT_GT(min_turn_memory_estimate(22), double(kDefaultMinTurnMemoryLimit));

  // run_baseline refuses the same before any work, and names bad methods and options.
  BaselineOptions o;
  o.method = "shortest-path";
  m = message_of([&] { run_baseline(big, o); });
  EXPECT_NE(m.find("Held-Karp"), std::string::npos) << m;
  o.method = "exhaustive";
  m = message_of([&] { run_baseline(nine, o); });
  EXPECT_NE(m.find("exhaustive"), std::string::npos) << m;
  o.method = "min-turn";
  o.memory_limit_mib = 1;  // the least accepted; 14 waypoints need about 7 MB
  const Instance fourteen = random_point_set(14, 14);
  m = message_of([&] { run_baseline(fourteen, o); });
  EXPECT_NE(m.find("memory limit"), std::string::npos) << m;
  EXPECT_NE(m.find("14 waypoints"), std::string::npos) << m;
  o.memory_limit_mib = 0.5;
  m = message_of([&] { run_baseline(six, o); });
  EXPECT_NE(m.find("--memory-limit"), std::string::npos) << m;
  o = BaselineOptions{};
  o.method = "cleverest";
  m = message_of([&] { o.validate(six); });
  for (const char* name : {"cleverest", "shortest-path", "min-turn", "nearest", "reference:NAME", "random", "exhaustive"})
    EXPECT_NE(m.find(name), std::string::npos) << m;
  Instance with_ref = six;
  with_ref.reference_orders["mine"] = all_orders(six)[3];
  o.method = "reference:theirs";
  m = message_of([&] { o.validate(with_ref); });
  EXPECT_NE(m.find("theirs"), std::string::npos) << m;
  EXPECT_NE(m.find("mine"), std::string::npos) << m;
  o.method = "random";
  o.count = 0;
  m = message_of([&] { o.validate(six); });
  EXPECT_NE(m.find("count"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------
// Solving: single orders, exhaustive, random.

TEST(Baselines, SingleOrderMethodsSolveTheirOrder) {
  const Instance in = random_instance(3, 5);
  for (const char* method : {"shortest-path", "min-turn", "nearest"}) {
    SCOPED_TRACE(method);
    BaselineOptions o;
    o.method = method;
    const Result r = run_baseline(in, o);
    ASSERT_TRUE(has_solution(r.status)) << to_string(r.status);
    EXPECT_EQ(r.method, std::string("baseline:") + method);
    const std::vector<int> expected = o.method == "shortest-path" ? shortest_path_order(in)
                                      : o.method == "min-turn"    ? min_turn_order(in, kDefaultMinTurnMemoryLimit)
                                                                  : nearest_neighbour_order(in);
    EXPECT_EQ(r.order, expected);
    const Result direct = solve_fixed_order(in, expected, FixedOrderOptions{});
    EXPECT_EQ(r.energy, direct.energy);
    const json b = file_fields(r)["baseline"];
    EXPECT_EQ(b["method"], method);
    EXPECT_DOUBLE_EQ(b["path_length"].get<double>(), path_length(in, r.order));
    EXPECT_DOUBLE_EQ(b["turning_angle"].get<double>(), total_turning_angle(in, r.order));
    EXPECT_TRUE(b["ordering_time_s"].is_number());
    if (o.method == "shortest-path") {
      EXPECT_EQ(b["objective"], "path_length");
    }
    if (o.method == "min-turn") {
      EXPECT_EQ(b["objective"], "turning_angle");
    }
    // The contract round-trips; the report is the file's, not read back.
    const Result back = result_from_json(result_to_json(r));
    EXPECT_EQ(back.method, r.method);
    EXPECT_EQ(back.order, r.order);
    EXPECT_EQ(back.energy, r.energy);
  }
  Instance with_ref = in;
  with_ref.reference_orders["paper-bonmin"] = {5, 4, 3, 2, 1};
  BaselineOptions o;
  o.method = "reference:paper-bonmin";
  const Result r = run_baseline(with_ref, o);
  EXPECT_EQ(r.method, "baseline:reference:paper-bonmin");
  EXPECT_EQ(r.order, (std::vector<int>{5, 4, 3, 2, 1}));
}

TEST(Baselines, ExhaustiveIsTheBestOfEveryOrderSolvedOneByOne) {
  const auto began = std::chrono::steady_clock::now();
  const Instance in = random_instance(11, 4);
  BaselineOptions o;
  o.method = "exhaustive";
  o.jobs = 2;
  std::vector<std::string> lines;
  const Result r = run_baseline(in, o, [&](const std::string& l) { lines.push_back(l); });
  const double pooled = seconds_since(began);

  // The same 24 solves, one by one in this process (after the pool is gone).
  std::vector<int> order = {1, 2, 3, 4};
  std::vector<std::pair<double, std::vector<int>>> solved;
  int failed = 0, solves = 0;
  do {
    const Result s = solve_fixed_order(in, order, FixedOrderOptions{});
    solves += s.nlp_solves;  // refinement passes included
    if (has_solution(s.status)) solved.push_back({s.energy, order});
    else ++failed;
  } while (std::next_permutation(order.begin(), order.end()));
  std::stable_sort(solved.begin(), solved.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  ASSERT_FALSE(solved.empty());

  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status);
  EXPECT_EQ(r.method, "baseline:exhaustive");
  EXPECT_EQ(r.order, solved[0].second);
  EXPECT_EQ(r.energy, solved[0].first);  // exactly: the same solve in another process
  EXPECT_GE(r.trajectory.size(), 4001u);  // samples chosen from the mesh
  EXPECT_EQ(file_fields(r)["total"], 24);
  EXPECT_EQ(file_fields(r)["evaluated"], 24);
  EXPECT_EQ(file_fields(r)["failed"], failed);
  EXPECT_EQ(file_fields(r)["not_evaluated"], 0);
  EXPECT_EQ(r.nlp_solves, solves);
  EXPECT_GE(r.nlp_solves, 24);
  const json best = file_fields(r)["best_orders"];
  ASSERT_EQ(best.size(), std::min<std::size_t>(10, solved.size()));
  for (std::size_t k = 0; k < best.size(); ++k) {
    EXPECT_EQ(best[k]["order"].get<std::vector<int>>(), solved[k].second) << k;
    EXPECT_EQ(best[k]["energy"].get<double>(), solved[k].first) << k;
  }
  EXPECT_FALSE(lines.empty());
  std::printf("exhaustive, 4 waypoints: best %s %.6f (%d failed); pool %.2f s, one by one %.2f s\n",
              format_order(r.order).c_str(), r.energy, failed, pooled, seconds_since(began) - pooled);
}

TEST(Baselines, RandomFloorIsReproducibleForAnyNumberOfJobs) {
  const Instance in = random_instance(4, 5);
  BaselineOptions o;
  o.method = "random";
  o.seed = 42;
  o.count = 6;
  o.jobs = 2;
  const Result two = run_baseline(in, o);
  o.jobs = 1;
  const Result one = run_baseline(in, o);
  ASSERT_TRUE(has_solution(two.status)) << to_string(two.status);
  EXPECT_EQ(two.order, one.order);
  EXPECT_EQ(two.energy, one.energy);
  const json da = file_fields(two)["random"]["draws"];
  const json db = file_fields(one)["random"]["draws"];
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i)
    for (const char* key : {"order", "status", "energy", "iterations"}) EXPECT_EQ(da[i][key], db[i][key]) << i << key;
  EXPECT_EQ(two.method, "baseline:random");
  EXPECT_EQ(file_fields(two)["baseline"]["seed"], 42);
  const json f = file_fields(two)["random"];
  const auto orders = random_orders(in, 42, 6);
  ASSERT_EQ(f["draws"].size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(f["draws"][i]["order"].get<std::vector<int>>(), orders[i]);
  EXPECT_EQ(f["best"].get<double>(), two.energy);
  EXPECT_LE(f["best"].get<double>(), f["median"].get<double>());
  EXPECT_LE(f["median"].get<double>(), f["worst"].get<double>());
  EXPECT_TRUE(std::find(orders.begin(), orders.end(), two.order) != orders.end());
}

TEST(Baselines, TimeLimitStopsExhaustiveHonestly) {
  const Instance in = random_instance(12, 7);  // 5040 orders: far more than 1.5 s of work
  BaselineOptions o;
  o.method = "exhaustive";
  o.jobs = 2;
  o.time_limit_s = 1.5;
  const auto began = std::chrono::steady_clock::now();
  const Result r = run_baseline(in, o);
  const double took = seconds_since(began);
  EXPECT_EQ(r.status, Status::TimeLimit);
  EXPECT_TRUE(std::isnan(r.energy));
  EXPECT_EQ(r.trajectory.size(), 0u);
  EXPECT_LT(file_fields(r)["evaluated"].get<int>(), 5040);
  EXPECT_EQ(file_fields(r)["total"], 5040);
  // What was found so far (on a loaded machine possibly nothing yet).
  if (file_fields(r)["solved"].get<int>() > 0) {
    ASSERT_TRUE(file_fields(r)["best_found"].is_object());
    EXPECT_EQ(file_fields(r)["best_found"]["order"].get<std::vector<int>>(), r.order);
    EXPECT_EQ(file_fields(r)["best_found"]["energy"], file_fields(r)["best_orders"][0]["energy"]);
  } else {
    EXPECT_TRUE(file_fields(r)["best_found"].is_null());
  }
  EXPECT_LT(took, 1.5 + 2.5);
  std::printf("exhaustive with a 1.5 s limit: %d of 5040 evaluated in %.2f s\n", file_fields(r)["evaluated"].get<int>(), took);
}

TEST(Baselines, InterruptStopsExhaustive) {
  const Instance in = random_instance(13, 4);
  BaselineOptions o;
  o.method = "exhaustive";
  o.jobs = 1;
  StopToken stop;
  stop.request_stop();
  const Result r = run_baseline(in, o, {}, stop);
  EXPECT_EQ(r.status, Status::Interrupted);
  EXPECT_EQ(r.search, SearchOutcome::Interrupted);
  EXPECT_LT(file_fields(r)["evaluated"].get<int>(), 24);
}

// ---------------------------------------------------------------------------------------
// The command line.

using CliRun = test_support::CommandRun;
using test_support::read_text;

class BaselineCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = (fs::temp_directory_path() / "multigoal-baseline-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static CliRun run(const std::string& args) { return test_support::run_multigoal(dir_, args); }
  static std::string paper(const std::string& name) { return std::string(MULTIGOAL_INSTANCES_DIR) + "/" + name + ".json"; }
  static fs::path dir_;
};

fs::path BaselineCli::dir_;

TEST_F(BaselineCli, ShortestPathOnAPaperInstanceWritesAResultThatVerifyAccepts) {
  const std::string out = (dir_ / "lin12a-shortest.json").string();
  const CliRun b = run("baseline " + quote(paper("LIN-12A")) + " --method shortest-path --out " + quote(out));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("energy:"), std::string::npos) << b.out;
  EXPECT_NE(b.err.find("[baseline]"), std::string::npos) << b.err;
  const json j = json::parse(read_text(out));
  EXPECT_EQ(j["method"], "baseline:shortest-path");
  EXPECT_TRUE(j["energy"].is_number());
  EXPECT_EQ(j["baseline"]["objective"], "path_length");
  const CliRun v = run("verify " + quote(out));
  EXPECT_EQ(v.code, 0) << v.out << v.err;

  const std::string out2 = (dir_ / "lin12a-bonmin.json").string();
  const CliRun r = run("baseline " + quote(paper("LIN-12A")) + " --method reference:paper-bonmin --quiet --out " +
                    quote(out2));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(json::parse(read_text(out2))["method"], "baseline:reference:paper-bonmin");
  std::printf("baseline shortest-path LIN-12A: %.2f s, verify %.2f s\n", b.seconds, v.seconds);
}

TEST_F(BaselineCli, BadInputExitsTwoWithAClearMessage) {
  struct Case {
    std::string args;
    std::vector<std::string> names;
  };
  const std::string lin12 = quote(paper("LIN-12A"));
  const std::vector<Case> cases = {
      {lin12 + " --method cleverest", {"cleverest", "shortest-path", "exhaustive", "reference:NAME"}},
      {lin12 + " --method exhaustive", {"8 waypoints", "12"}},
      {lin12 + " --method reference:nope", {"nope", "paper-multistart", "paper-bonmin"}},
      {lin12 + " --method min-turn --memory-limit 1", {"memory limit", "12 waypoints"}},
      {lin12 + " --method random --count 0", {"count"}},
      {lin12 + " --method shortest-path --out /nonexistent-dir/x.json", {"cannot write"}},
      {lin12, {"--method"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliRun r = run("baseline " + c.args);
    EXPECT_EQ(r.code, 2) << r.err;
    for (const auto& n : c.names) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 5.0);
  }
}

}  // namespace
}  // namespace multigoal
