// The multi-start heuristic (heuristic/multistart.hpp), end to end: the same seed gives
// the same answer for any number of worker processes; on 5-waypoint instances it is
// compared with the exhaustive optimum over all 120 orders; the result JSON follows the
// result contract (docs/formats.md, Result); a tight time limit ends the run honestly; and the `heuristic`
// command writes a result that `verify` accepts and rejects bad options with exit 2.
//
// Small instances are built in code (fixed-order solves there take ~0.05 s), so the
// whole file stays fast.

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

#include "heuristic/candidate_orders.hpp"
#include "heuristic/multistart.hpp"
#include "model/instance.hpp"
#include "run/worker_pool.hpp"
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



// The five faces of a die: four corners and the centre, so the two diagonals are
// 3-point segments through the centre.
Instance dice_instance() {
  return make_instance("dice-5", {{0.2, 0.3}, {0.6, 0.3}, {0.2, 0.7}, {0.6, 0.7}, {0.4, 0.5}});
}

// Five equally spaced points on one line.
Instance line_instance() {
  return make_instance("line-5", {{0.0, 0.6}, {0.2, 0.5}, {0.4, 0.4}, {0.6, 0.3}, {0.8, 0.2}});
}

std::string format_order(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

// The small instance of the reproducibility and JSON tests, solved once with 2 jobs.
const Instance& six_waypoints() {
  static const Instance in = random_instance(7, 6);
  return in;
}

MultistartOptions small_options(int jobs) {
  MultistartOptions o;
  o.nlp_top = 12;  // enough to exercise several rounds of dispatch on 1 or 2 workers
  o.jobs = jobs;
  return o;
}

const Result& six_waypoints_result() {
  static const Result r = run_multistart(six_waypoints(), small_options(2));
  return r;
}

// ---------------------------------------------------------------------------------------
// Reproducibility: the same seed gives the same answer with 1 and with 2 workers.

TEST(Multistart, SameSeedSameResultForAnyNumberOfJobs) {
  const auto began = std::chrono::steady_clock::now();
  const Instance& in = six_waypoints();
  std::vector<std::string> progress;
  const Result one = run_multistart(in, small_options(1), [&](const std::string& line) { progress.push_back(line); });
  const Result& two = six_waypoints_result();
  ASSERT_TRUE(has_solution(one.status)) << to_string(one.status);
  ASSERT_TRUE(has_solution(two.status)) << to_string(two.status);
  EXPECT_EQ(one.order, two.order);
  EXPECT_EQ(one.energy, two.energy);  // exactly: the same solves, only in other processes
  EXPECT_EQ(one.passage_times, two.passage_times);
  EXPECT_EQ(file_fields(one)["best_rank"], file_fields(two)["best_rank"]);
  EXPECT_EQ(file_fields(one)["candidate_summary"], file_fields(two)["candidate_summary"]);
  const json a = file_fields(one)["candidates"];
  const json b = file_fields(two)["candidates"];
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("candidate " + std::to_string(i));
    EXPECT_EQ(a[i]["rank"], b[i]["rank"]);
    EXPECT_EQ(a[i]["order"], b[i]["order"]);
    EXPECT_EQ(a[i]["turning_angle"], b[i]["turning_angle"]);
    EXPECT_EQ(a[i]["status"], b[i]["status"]);
    EXPECT_EQ(a[i]["energy"], b[i]["energy"]);
    EXPECT_EQ(a[i]["iterations"], b[i]["iterations"]);
  }
  EXPECT_EQ(file_fields(one)["params"]["jobs"], 1);
  EXPECT_EQ(file_fields(two)["params"]["jobs"], 2);
  // Progress: a summary line, then one line per solve.
  ASSERT_FALSE(progress.empty());
  EXPECT_NE(progress[0].find("candidates:"), std::string::npos) << progress[0];
  EXPECT_EQ(progress.size(), a.size() + 1);
  std::printf("6 waypoints: order %s, energy %.6f, rank %d; %.2f s for the test\n", format_order(one.order).c_str(),
              one.energy, file_fields(one)["best_rank"].get<int>(), seconds_since(began));
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------
// The heuristic against the exhaustive optimum over all 5! = 120 orders.

struct Exhaustive {
  std::vector<std::pair<double, std::vector<int>>> solved;  // (energy, order), sorted by energy
  std::map<std::vector<int>, double> energy_of;             // solved orders only
  int failed = 0;
};

// Every order solved by solve_fixed_order with default options, two orders at a time in
// worker processes (the solves are independent; two processes use both cores).
Exhaustive solve_every_order(const Instance& in) {
  std::vector<int> order(in.waypoints.size());
  std::iota(order.begin(), order.end(), 1);
  std::vector<json> tasks;
  do tasks.push_back({{"order", order}});
  while (std::next_permutation(order.begin(), order.end()));

  WorkerPool pool(2, [in](const json& task) -> json {
    const Result r = solve_fixed_order(in, task["order"].get<std::vector<int>>(), FixedOrderOptions{});
    return {{"status", to_string(r.status)}, {"energy", has_solution(r.status) ? json(r.energy) : json(nullptr)}};
  });
  const auto outcomes = pool.run_all(tasks, 0.0);
  Exhaustive e;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& o = outcomes[i];
    if (!o.ok || !o.reply["energy"].is_number()) {
      ++e.failed;
      continue;
    }
    const std::vector<int> ord = tasks[i]["order"].get<std::vector<int>>();
    const double energy = o.reply["energy"].get<double>();
    e.solved.push_back({energy, ord});
    e.energy_of[ord] = energy;
  }
  std::sort(e.solved.begin(), e.solved.end());
  return e;
}

struct Comparison {
  double best_energy, heuristic_energy, gap;
  std::vector<int> best_order;
  int optimum_rank;      // among the generated candidates (by turning angle), -1: not generated
  int distinct;          // candidates generated
  int heuristic_place;   // 1 + number of orders with a strictly lower energy
};

Comparison compare(const Instance& in, const MultistartOptions& options, double* seconds) {
  const auto began = std::chrono::steady_clock::now();
  const Exhaustive e = solve_every_order(in);
  const double exhaustive_s = seconds_since(began);
  const Result h = run_multistart(in, options);
  const double heuristic_s = seconds_since(began) - exhaustive_s;
  *seconds = seconds_since(began);

  EXPECT_EQ(e.failed, 0) << "orders without a solution";
  EXPECT_FALSE(e.solved.empty());
  EXPECT_TRUE(has_solution(h.status)) << to_string(h.status);
  Comparison c{};
  if (e.solved.empty() || !has_solution(h.status)) return c;
  c.best_energy = e.solved.front().first;
  c.best_order = e.solved.front().second;
  c.heuristic_energy = h.energy;
  c.gap = (h.energy - c.best_energy) / c.best_energy;
  c.optimum_rank = -1;
  const auto candidates = generate_candidate_orders(in, options.candidates);
  c.distinct = static_cast<int>(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i].order == c.best_order) c.optimum_rank = static_cast<int>(i) + 1;
  c.heuristic_place = 1 + static_cast<int>(std::count_if(e.solved.begin(), e.solved.end(), [&](const auto& s) {
                        return s.first < h.energy * (1 - 1e-12);
                      }));

  // Same solver, same options, same order: the heuristic's energies are the exhaustive
  // ones, to the last bit, and its answer is the minimum over what it solved.
  const json evaluated = file_fields(h)["candidates"];
  for (const auto& cand : evaluated) {
    if (!cand["energy"].is_number()) continue;
    const auto order = cand["order"].get<std::vector<int>>();
    if (!e.energy_of.count(order)) {
      ADD_FAILURE() << "solved by the heuristic, not by the exhaustive run: " << format_order(order);
      continue;
    }
    EXPECT_EQ(cand["energy"].get<double>(), e.energy_of.at(order)) << format_order(order);
    EXPECT_LE(h.energy, cand["energy"].get<double>());
  }
  EXPECT_GE(h.energy, c.best_energy);

  std::printf(
      "%-16s exhaustive: best %.6f (order %s), 2nd %.6f, %.2f s | heuristic: %.6f (order %s, rank %d), gap %.3f%%, "
      "place %d of %zu, %.2f s | optimum's candidate rank %d of %d (nlp_top %d)\n",
      in.name.c_str(), c.best_energy, format_order(c.best_order).c_str(), e.solved.size() > 1 ? e.solved[1].first : NAN,
      exhaustive_s, h.energy, format_order(h.order).c_str(), file_fields(h)["best_rank"].get<int>(), 100 * c.gap,
      c.heuristic_place, e.solved.size(), heuristic_s, c.optimum_rank, c.distinct, options.nlp_top);
  std::fflush(stdout);  // before the next fork: see the BUG note in test_worker_pool.cpp
  return c;
}

// Random points (random_instance, seed 5), default options. Measured: the optimum
// (2 1 4 5 3, energy 36.988159; the next order 39.705487) is candidate 14 of 101 by
// turning angle, inside nlp_top = 30, and the heuristic finds it exactly (gap 0). Seeds
// 1, 2, 3, 4 and 6, tried the same way, put the optimum at candidate rank 1, 1, 1, 1, 3,
// all at gap 0; seed 5 is kept because its optimum is furthest down the list.
TEST(MultistartVsExhaustive, RandomFiveWaypointsDefaultOptions) {
  const Instance in = random_instance(5, 5);
  MultistartOptions options;  // defaults, nlp_top 30
  options.jobs = 2;
  double seconds = 0;
  const Comparison c = compare(in, options, &seconds);
  EXPECT_LE(c.gap, 5e-3) << in.name;
  EXPECT_GE(c.optimum_rank, 1) << in.name << ": the optimal order was not generated";
  EXPECT_LE(c.optimum_rank, options.nlp_top);
}

// Five points on one line: the heuristic's segments carry the whole structure. The
// exhaustive run (compare(), as above) was measured once and is not repeated here, to keep
// the file fast: optimum 1 2 3 4 5 at 33.231349, the next order 33.643209 (1.2% above);
// the optimum is candidate 6 of 22 and the heuristic found it (gap 0).
TEST(MultistartVsExhaustive, FivePointsOnALineDefaultOptions) {
  const double exhaustive_best = 33.231349;
  MultistartOptions options;
  options.jobs = 2;
  const auto began = std::chrono::steady_clock::now();
  const Result h = run_multistart(line_instance(), options);
  ASSERT_TRUE(has_solution(h.status)) << to_string(h.status);
  const double gap = (h.energy - exhaustive_best) / exhaustive_best;
  EXPECT_LE(gap, 5e-3) << "heuristic " << h.energy;
  EXPECT_GE(gap, -1e-6) << "below the exhaustive optimum: the recorded figure is stale";
  EXPECT_EQ(h.order, (std::vector<int>{1, 2, 3, 4, 5}));
  std::printf("line-5: heuristic %.6f (order %s, rank %d), gap %.3f%% to the recorded optimum, %.2f s\n", h.energy,
              format_order(h.order).c_str(), file_fields(h)["best_rank"].get<int>(), 100 * gap, seconds_since(began));
  std::fflush(stdout);
}

// A known limitation of the paper's method, documented here rather than hidden: on the
// die's five faces the exhaustive optimum (compare(), measured once: 38.617408, the next
// order 40.555832) visits the centre first, 5 4 3 1 2, which splits both diagonals
// (1-5-4 and 2-5-3, the two segments of step 1). Chosen segments are traversed whole and
// the centre is inside both, so it is never next to the start; no option changes that
// (checked on the generated lists: --angle-tol 0 to 89 deg, which still finds only the
// two diagonals, --whole-lines, alpha = beta = 0.05). The heuristic ends 15.0% above the
// optimum (44.417588, order 3 4 5 1 2 at candidate rank 13 of 24; the 4th best of the
// 120 orders). The test re-solves only the optimal order and asserts the reason.
TEST(MultistartVsExhaustive, DiceIsALimitationOfWholeSegments) {
  const Instance in = dice_instance();
  const std::vector<int> optimum{5, 4, 3, 1, 2};
  const auto began = std::chrono::steady_clock::now();
  const Result best = solve_fixed_order(in, optimum, FixedOrderOptions{});
  ASSERT_TRUE(has_solution(best.status)) << to_string(best.status);
  EXPECT_NEAR(best.energy, 38.617408, 1e-5);
  MultistartOptions options;
  options.jobs = 2;
  const Result h = run_multistart(in, options);
  ASSERT_TRUE(has_solution(h.status)) << to_string(h.status);
  const double gap = (h.energy - best.energy) / best.energy;
  EXPECT_GT(gap, 0.05) << "the heuristic now reaches the centre-first optimum: update this test and docs/heuristic.md";
  for (const auto& c : generate_candidate_orders(in, options.candidates))
    EXPECT_NE(c.order, optimum) << "the centre-first order is now generated: update this test and docs/heuristic.md";
  std::printf("dice-5: optimum 5 4 3 1 2 %.6f, heuristic %.6f (order %s, rank %d), gap %.3f%%, %.2f s\n", best.energy,
              h.energy, format_order(h.order).c_str(), file_fields(h)["best_rank"].get<int>(), 100 * gap,
              seconds_since(began));
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------
// The result file.

TEST(Multistart, ResultJsonFollowsTheContract) {
  const Result& r = six_waypoints_result();
  const MultistartOptions options = small_options(2);
  const json j = result_to_json(r);

  EXPECT_EQ(j["method"], "multistart");
  EXPECT_TRUE(j["status"] == "optimal" || j["status"] == "acceptable") << j["status"];
  EXPECT_EQ(j["search_outcome"], "complete") << "every candidate solved, no limit";
  ASSERT_TRUE(j["params"].is_object());
  for (const char* key : {"alpha", "beta", "segment_rounds", "join_rounds", "angle_tolerance_deg",
                          "include_sub_segments", "nlp_top", "jobs", "time_limit_s", "solve"})
    EXPECT_TRUE(j["params"].contains(key)) << "params." << key;
  EXPECT_EQ(j["params"]["nlp_top"], options.nlp_top);
  EXPECT_EQ(j["params"]["alpha"], options.candidates.alpha);
  EXPECT_EQ(j["seed"], options.candidates.seed);

  ASSERT_TRUE(j["candidate_summary"].is_object());
  const json& s = j["candidate_summary"];
  for (const char* key : {"segments_found", "orders_generated", "distinct_orders", "evaluated"})
    ASSERT_TRUE(s.contains(key) && s[key].is_number_integer()) << "candidate_summary." << key;
  EXPECT_EQ(s["orders_generated"], options.candidates.segment_rounds * options.candidates.join_rounds);
  EXPECT_GE(s["distinct_orders"].get<int>(), 1);
  EXPECT_LE(s["distinct_orders"].get<int>(), 720);  // 6! orders at most
  EXPECT_EQ(s["evaluated"], std::min(options.nlp_top, s["distinct_orders"].get<int>()));

  ASSERT_TRUE(j["candidates"].is_array());
  const json& cands = j["candidates"];
  ASSERT_EQ(cands.size(), s["evaluated"].get<std::size_t>());
  int solved = 0;
  double lowest = std::numeric_limits<double>::infinity();
  int lowest_rank = -1;
  double previous_angle = -1.0;
  std::set<std::vector<int>> distinct;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    SCOPED_TRACE("candidate " + std::to_string(i));
    const json& c = cands[i];
    for (const char* key : {"rank", "order", "turning_angle", "status", "energy", "solve_time_s"})
      ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    EXPECT_EQ(c["rank"], static_cast<int>(i) + 1);
    const double angle = c["turning_angle"].get<double>();
    EXPECT_GE(angle, previous_angle - 1e-9) << "candidates not sorted by turning angle";
    previous_angle = angle;
    const auto order = c["order"].get<std::vector<int>>();
    EXPECT_NO_THROW(check_visit_order(six_waypoints(), order));
    EXPECT_NEAR(angle, total_turning_angle(six_waypoints(), order), 1e-12);
    distinct.insert(order);
    const Status st = status_from_string(c["status"].get<std::string>());
    EXPECT_GE(c["solve_time_s"].get<double>(), 0.0);
    ++solved;
    if (has_solution(st)) {
      ASSERT_TRUE(c["energy"].is_number());
      if (c["energy"].get<double>() < lowest) {
        lowest = c["energy"].get<double>();
        lowest_rank = static_cast<int>(i) + 1;
      }
    } else {
      EXPECT_TRUE(c["energy"].is_null());
    }
  }
  EXPECT_EQ(distinct.size(), cands.size()) << "an order was solved twice";
  // Every solve counts, the refinement passes of each candidate included.
  int solves = 0;
  for (const json& c : cands) solves += c.value("nlp_solves", 0);
  EXPECT_GE(solves, solved);
  EXPECT_EQ(j["nlp_solves"], solves);
  EXPECT_EQ(j["best_rank"], lowest_rank);
  ASSERT_GE(lowest_rank, 1);
  const json& best = cands[lowest_rank - 1];
  EXPECT_EQ(best["energy"].get<double>(), j["energy"].get<double>());
  EXPECT_EQ(best["order"], j["order"]);
  // The winner's trajectory comes with it.
  EXPECT_EQ(j["passage_times"].size(), six_waypoints().waypoints.size());
  EXPECT_GE(j["trajectory"]["t"].size(), 4001u);  // samples chosen from the mesh
  EXPECT_EQ(j["instance"]["name"], six_waypoints().name);

  // It reads back as a Result (the report is the file's, not read back).
  const Result back = result_from_json(j);
  EXPECT_EQ(back.method, "multistart");
  EXPECT_EQ(back.energy, r.energy);
  EXPECT_EQ(back.order, r.order);
}

// ---------------------------------------------------------------------------------------
// A tight time limit on a paper instance.

TEST(Multistart, TinyTimeLimitEndsTheRunHonestly) {
  const Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LAT-18.json");
  MultistartOptions options;
  options.jobs = 2;
  options.time_limit_s = 0.05;
  const auto began = std::chrono::steady_clock::now();
  const Result r = run_multistart(in, options);
  const double wall = seconds_since(began);
  EXPECT_LT(wall, 3.0) << "a 0.05 s limit";
  EXPECT_EQ(r.method, "multistart");

  const json cands = file_fields(r)["candidates"];
  ASSERT_EQ(cands.size(), static_cast<std::size_t>(options.nlp_top));
  int solved = 0, ran = 0, stopped = 0, passes = 0;
  double lowest = std::numeric_limits<double>::infinity();
  double lowest_accurate = lowest;
  std::map<std::string, int> statuses;
  for (const auto& c : cands) {
    ASSERT_TRUE(c.contains("rank") && c.contains("order") && c.contains("status")) << c.dump();
    const Status st = status_from_string(c["status"].get<std::string>());
    ++statuses[c["status"].get<std::string>()];
    if (c["solve_time_s"].is_number()) {
      ++ran;
      // A solve that ran may have refined its mesh: one NLP solve per pass.
      passes += c["nlp_solves"].get<int>();
      EXPECT_GE(c["nlp_solves"].get<int>(), 1) << c.dump();
    }
    if (has_solution(st)) {
      ++solved;
      lowest = std::min(lowest, c["energy"].get<double>());
      if (is_accurate(st)) lowest_accurate = std::min(lowest_accurate, c["energy"].get<double>());
    } else {
      EXPECT_TRUE(!c.contains("energy") || c["energy"].is_null()) << c.dump();
      EXPECT_TRUE(st == Status::TimeLimit || st == Status::NotRun || st == Status::NumericalFailure ||
                  st == Status::IterationLimit || st == Status::Infeasible)
          << c.dump();
      if (st == Status::TimeLimit || st == Status::NotRun) ++stopped;
      // Not run at all: it says why.
      if (c["solve_time_s"].is_null()) {
        EXPECT_TRUE(c.contains("failure")) << c.dump();
      }
    }
  }
  EXPECT_GT(stopped, 0) << "30 LAT-18 solves cannot fit in 0.05 s";
  EXPECT_EQ(r.nlp_solves, passes);
  if (solved == 0) {
    EXPECT_EQ(r.status, Status::TimeLimit) << to_string(r.status);
    EXPECT_TRUE(std::isnan(r.energy));
    EXPECT_TRUE(r.trajectory.t.empty());
    EXPECT_EQ(file_fields(r)["best_rank"], -1);
  } else {
    EXPECT_TRUE(has_solution(r.status));
    // ranks_before: the lowest accurate energy when there is one (a cut-short mesh may
    // leave a lower inaccurate one behind it), else the lowest of all.
    EXPECT_EQ(r.energy, std::isfinite(lowest_accurate) ? lowest_accurate : lowest);
  }
  EXPECT_NO_THROW(check_visit_order(in, r.order));  // an order is reported even so
  // The file can be written and read back.
  const Result back = result_from_json(result_to_json(r));
  EXPECT_EQ(back.status, r.status);
  std::string summary;
  for (const auto& [k, v] : statuses) summary += " " + k + " " + std::to_string(v);
  std::printf("LAT-18, time limit 0.05 s: %.2f s, status %s, %d ran, %d solved;%s\n", wall, to_string(r.status), ran,
              solved, summary.c_str());
  std::fflush(stdout);
}

TEST(Multistart, BadOptionsAreRejectedNamingTheOption) {
  const Instance& in = six_waypoints();
  auto message = [&](auto change) {
    MultistartOptions o;
    change(o);
    try {
      run_multistart(in, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](MultistartOptions& o) { o.nlp_top = 0; }).find("nlp-top"), std::string::npos);
  EXPECT_NE(message([](MultistartOptions& o) { o.jobs = -1; }).find("jobs"), std::string::npos);
  EXPECT_NE(message([](MultistartOptions& o) { o.time_limit_s = -1; }).find("time-limit"), std::string::npos);
  EXPECT_NE(message([](MultistartOptions& o) { o.time_limit_s = NAN; }).find("time-limit"), std::string::npos);
  EXPECT_NE(message([](MultistartOptions& o) { o.candidates.alpha = 0; }).find("alpha"), std::string::npos);
  EXPECT_NE(message([](MultistartOptions& o) { o.solve.segments = 0; }).find("segments"), std::string::npos);
}

// ---------------------------------------------------------------------------------------
// The command line.

using test_support::read_text;

class MultistartCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = (fs::temp_directory_path() / "multigoal-multistart-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  using Run = test_support::CommandRun;
  static Run run(const std::string& args) { return test_support::run_multigoal(dir_, args); }
  static std::string write_instance(const Instance& in) {
    const fs::path p = dir_ / (in.name + ".json");
    std::ofstream(p) << instance_to_json(in).dump(2);
    return p.string();
  }

  static fs::path dir_;
};

fs::path MultistartCli::dir_;

TEST_F(MultistartCli, HeuristicWritesAResultThatVerifyAccepts) {
  const std::string instance = write_instance(random_instance(5, 5));
  const std::string out = (dir_ / "heuristic-result.json").string();
  const Run h = run("heuristic " + quote(instance) + " --paper-only --jobs 2 --quiet --out " + quote(out));
  ASSERT_EQ(h.code, 0) << h.err;
  EXPECT_TRUE(h.out.empty()) << "--quiet: " << h.out;
  EXPECT_TRUE(h.err.empty()) << "--quiet: " << h.err;
  json j;
  ASSERT_NO_THROW(j = json::parse(read_text(out)));
  EXPECT_EQ(j["method"], "multistart");
  EXPECT_EQ(j["params"]["jobs"], 2);
  EXPECT_TRUE(j["energy"].is_number());
  const Run v = run("verify " + quote(out));
  EXPECT_EQ(v.code, 0) << v.out << v.err;

  // Without --quiet: progress on stderr, a summary on stdout (3 solves, to stay quick).
  const std::string out2 = (dir_ / "heuristic-result-2.json").string();
  const Run loud = run("heuristic " + quote(instance) + " --paper-only --jobs 1 --nlp-top 3 --out " + quote(out2));
  ASSERT_EQ(loud.code, 0) << loud.err;
  EXPECT_NE(loud.err.find("[multistart]"), std::string::npos) << loud.err;
  EXPECT_NE(loud.out.find("energy:"), std::string::npos) << loud.out;
  const json j2 = json::parse(read_text(out2));
  EXPECT_EQ(j2["params"]["nlp_top"], 3);
  EXPECT_EQ(j2["candidates"].size(), 3u);
  std::printf("heuristic --jobs 2: %.2f s, verify %.2f s, --jobs 1: %.2f s\n", h.seconds, v.seconds, loud.seconds);
}

TEST_F(MultistartCli, BadOptionsExitTwoNamingTheOption) {
  const std::string instance = write_instance(random_instance(5, 5));
  struct Case {
    const char* args;
    const char* names;
  };
  const Case cases[] = {
      {"--alpha 0", "alpha"},          {"--beta 1.5", "beta"},
      {"--nlp-top 0", "nlp-top"},      {"--jobs -1", "jobs"},
      {"--time-limit -1", "time-limit"}, {"--segment-rounds 0", "segment-rounds"},
      {"--angle-tol 90", "angle-tol"}, {"--segments 0", "segments"},
      {"--nlp-top abc", "nlp-top"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const std::string out = (dir_ / "never-written.json").string();
    const Run r = run("heuristic " + quote(instance) + " " + c.args + " --out " + quote(out));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "a result was written for a bad option";
    EXPECT_LT(r.seconds, 5.0) << "checked before any solving";
  }
}

}  // namespace
}  // namespace multigoal
