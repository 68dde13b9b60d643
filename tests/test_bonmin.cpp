// The real Bonmin on the assignment MINLP (minlp/run_bonmin): on 4 waypoints its order
// and energy are those of the best of all 24 orders solved one by one; a time limit, a
// node limit and SIGINT end the run with an honest status and a valid result; bad
// options are refused before anything runs.
//
// Run time (2 cores, unloaded): about 15 s in all, most of it the two exhaustive
// comparisons (24 fixed-order solves and one Bonmin run each).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "minlp/run_bonmin.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::quote;
using test_support::random_instance;
using test_support::run_multigoal;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using test_support::all_orders;

BonminOptions quiet_options() {
  BonminOptions o;
  o.bonmin_log = false;
  return o;
}

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("multigoal-test-bonmin-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  test_support::remove_at_exit(dir);
  return dir;
}

class BonminExhaustive : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(BonminExhaustive, FindsTheBestOfAllOrdersOnFourWaypoints) {
  const Instance in = random_instance(GetParam(), 4);
  const auto energies = all_orders(in);
  const auto best = std::min_element(energies.begin(), energies.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  ASSERT_TRUE(std::isfinite(best->second));

  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run_bonmin(in, quiet_options());
  const double seconds = seconds_since(t0);
  const auto b = file_fields(r)["bonmin"];
  std::cout << in.name << ": best of 24 " << best->second << "; bonmin " << r.energy << " (objective "
            << b["objective"] << "), nodes " << b["nodes"] << ", " << seconds << " s wall, " << b["cpu_time_s"]
            << " s CPU in Bonmin\n";

  EXPECT_EQ(r.method, "bonmin");
  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status) << " " << b.dump();
  EXPECT_NO_THROW(check_visit_order(in, r.order));
  EXPECT_NEAR(r.energy, best->second, 1e-3 * best->second);
  // The order is the best one, or one within 0.1% of it (a near tie).
  EXPECT_LE(energies.at(r.order), best->second * (1 + 1e-3));
  EXPECT_EQ(r.passage_times.size(), in.waypoints.size());
  EXPECT_FALSE(r.trajectory.t.empty());

  // Bonmin's own account: the tree was searched to the end, and its objective for the
  // order is the fixed-order energy of that order (the same NLP, solved from another
  // start, so equal to a local-optimum tolerance).
  EXPECT_EQ(r.search, SearchOutcome::Complete);
  EXPECT_EQ(b["status"], "success");
  EXPECT_EQ(b["mip_status"], "FeasibleOptimal");
  EXPECT_GT(b["nodes"].get<int>(), 0);
  ASSERT_TRUE(b["objective"].is_number());
  EXPECT_NEAR(b["objective"].get<double>(), r.energy, 1e-3 * r.energy);

  // Incumbents as Bonmin found them: improving, in time order, ending at its answer.
  const auto history = file_fields(r)["incumbent_history"];
  ASSERT_FALSE(history.empty());
  for (std::size_t i = 1; i < history.size(); ++i) {
    EXPECT_LT(history[i]["energy"].get<double>(), history[i - 1]["energy"].get<double>());
    EXPECT_GE(history[i]["time_s"].get<double>(), history[i - 1]["time_s"].get<double>());
  }
  EXPECT_EQ(history.back()["order"].get<std::vector<int>>(), r.order);
  EXPECT_NEAR(history.back()["energy"].get<double>(), b["objective"].get<double>(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(RandomInstances, BonminExhaustive, ::testing::Values(7u, 11u));

TEST(Bonmin, TimeLimitEndsTheRunWithAnHonestStatus) {
  const Instance in = random_instance(5, 12, 4.0);
  BonminOptions o = quiet_options();
  o.time_limit_s = 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run_bonmin(in, o);
  const double seconds = seconds_since(t0);
  const auto b = file_fields(r)["bonmin"];
  std::cout << "12 waypoints, 2 s limit: " << seconds << " s wall (margin " << seconds - o.time_limit_s
            << " s), Bonmin " << b["wall_time_s"] << " s wall, " << b["cpu_time_s"] << " s CPU, status "
            << to_string(r.status) << ", outcome " << (r.search ? to_string(*r.search) : "none") << ", nodes " << b["nodes"]
            << ", stopped by " << b["stopped_by"] << ", worker " << b["worker_failure"] << "\n";

  // Generous: the limit holds up to Bonmin's wrap-up, the worker guard and the re-solve
  // of an order it may have found. The measured margin is printed above.
  EXPECT_LT(seconds, o.time_limit_s + 10.0);
  // No 12-waypoint tree is exhausted in 2 s.
  EXPECT_EQ(r.search, SearchOutcome::TimeLimit);
  EXPECT_EQ(r.method, "bonmin");
  if (r.order.empty()) {
    EXPECT_EQ(r.status, Status::TimeLimit);
    EXPECT_TRUE(std::isnan(r.energy));
  } else {
    EXPECT_NO_THROW(check_visit_order(in, r.order));
    EXPECT_TRUE(has_solution(r.status) || r.status == Status::TimeLimit) << to_string(r.status);
  }
  // The result is a valid file in the contract either way.
  EXPECT_NO_THROW(result_from_json(result_to_json(r)));
}

TEST(Bonmin, NodeLimitIsRespected) {
  const Instance in = random_instance(7, 4);
  BonminOptions o = quiet_options();
  o.node_limit = 3;
  const Result r = run_bonmin(in, o);
  const auto b = file_fields(r)["bonmin"];
  std::cout << "node limit 3: nodes " << b["nodes"] << ", outcome " << (r.search ? to_string(*r.search) : "none") << ", status "
            << to_string(r.status) << "\n";
  ASSERT_TRUE(b["nodes"].is_number()) << b.dump();
  EXPECT_LE(b["nodes"].get<int>(), 3);
  // The 4-waypoint trees above take tens of nodes, so the limit is what ended this one.
  EXPECT_EQ(r.search, SearchOutcome::NodeLimit);
  if (r.order.empty()) EXPECT_EQ(r.status, Status::IterationLimit);
  else EXPECT_TRUE(has_solution(r.status)) << to_string(r.status);
}

TEST(Bonmin, BadOptionsAreRefusedBeforeAnyWork) {
  const Instance in = random_instance(7, 4);
  auto refused = [&](auto change, const std::string& names) {
    BonminOptions o = quiet_options();
    change(o);
    try {
      run_bonmin(in, o);
      ADD_FAILURE() << "accepted, expected a complaint about " << names;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  refused([](BonminOptions& o) { o.algorithm = "B-XX"; }, "algorithm");
  refused([](BonminOptions& o) { o.algorithm = "b-bb"; }, "algorithm");  // Bonmin's spelling only
  refused([](BonminOptions& o) { o.variable_selection = "best"; }, "variable_selection");
  refused([](BonminOptions& o) { o.time_limit_s = -1; }, "time_limit");
  refused([](BonminOptions& o) { o.time_limit_s = std::nan(""); }, "time_limit");
  refused([](BonminOptions& o) { o.node_limit = -5; }, "node_limit");
  refused([](BonminOptions& o) { o.node_limit = 1L << 40; }, "node_limit");
  refused([](BonminOptions& o) { o.setup.segments = 0; }, "segments");
  refused([](BonminOptions& o) { o.setup.min_phase_duration = 1.0; }, "min_phase_duration");
  refused([](BonminOptions& o) { o.start_order = {1, 2, 2, 4}; }, "start_order");
}

// --- the command line

std::filesystem::path write_instance(const std::filesystem::path& dir, const Instance& in) {
  const auto path = dir / (in.name + ".json");
  write_json_file(path.string(), instance_to_json(in));
  return path;
}

TEST(BonminCli, RefusesBadOptionsWithExitCode2) {
  const auto dir = scratch_dir("cli-bad");
  const auto inst = write_instance(dir, random_instance(7, 4));
  auto expect_refused = [&](const std::string& args, const std::string& needle) {
    const auto run = run_multigoal(dir, "bonmin " + quote(inst.string()) + " " + args);
    EXPECT_EQ(run.code, 2) << args << "\n" << run.err;
    EXPECT_NE(run.err.find(needle), std::string::npos) << args << "\n" << run.err;
    EXPECT_LT(run.seconds, 5.0) << "refused only after work: " << args;
  };
  expect_refused("--algorithm B-XX", "algorithm");
  expect_refused("--time-limit -3", "time_limit");
  expect_refused("--node-limit -1", "node_limit");
  expect_refused("--heuristics lots", "heuristics");
  expect_refused("--start-order 1,2,3", "--start-order");
  expect_refused("--out " + quote((dir / "no-such-dir" / "r.json").string()), "no-such-dir");
}

TEST(BonminCli, WritesAResultInTheContract) {
  const auto dir = scratch_dir("cli-run");
  const Instance in = random_instance(11, 3);  // 3 waypoints: a small tree, a quick run
  const auto inst = write_instance(dir, in);
  const auto out = dir / "r.json";
  const auto run = run_multigoal(dir, "bonmin " + quote(inst.string()) + " --out " + quote(out.string()));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("energy:"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("[bonmin] done"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("Cbc0001I"), std::string::npos) << "Bonmin's own log should be on stderr";
  const Result r = load_result(out.string());
  EXPECT_EQ(r.method, "bonmin");
  EXPECT_TRUE(has_solution(r.status));
  EXPECT_NO_THROW(check_visit_order(in, r.order));
}

TEST(BonminCli, SigintWritesAValidResult) {
  const auto dir = scratch_dir("cli-sigint");
  const auto inst = write_instance(dir, random_instance(5, 12, 4.0));
  const auto out = dir / "r.json";
  // sh starts the run in the background, interrupts it after 2 s and waits for it.
  const std::string script = quote(MULTIGOAL_BINARY) + " bonmin " + quote(inst.string()) + " --quiet --out " +
                             quote(out.string()) + " & p=$!; sleep 2; kill -INT $p; wait $p";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(("sh -c " + quote(script) + " 2>/dev/null").c_str());
  const double seconds = seconds_since(t0);
  std::cout << "SIGINT after 2 s: exit " << WEXITSTATUS(status) << " after " << seconds << " s\n";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);  // no solution: nothing was re-solved
  EXPECT_LT(seconds, 2.0 + 10.0);
  const Result r = load_result(out.string());
  EXPECT_EQ(r.method, "bonmin");
  EXPECT_EQ(r.status, Status::Interrupted);
  EXPECT_TRUE(std::isnan(r.energy));
  EXPECT_EQ(r.search, SearchOutcome::Interrupted);
}

}  // namespace
}  // namespace multigoal
