// The serial branch-and-bound over the visit order (minlp/branch_and_bound): with the
// tree exhausted it finds the best of all orders solved one by one; limits end it with a
// valid result and say so.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "minlp/branch_and_bound.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/tree_search_report.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::all_orders;

void expect_valid(const Instance& in, const Result& r) {
  EXPECT_EQ(r.method, "bnb");
  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status);
  EXPECT_NO_THROW(check_visit_order(in, r.order));
  EXPECT_TRUE(std::isfinite(r.energy));
  EXPECT_GT(r.energy, 0.0);
  EXPECT_EQ(r.passage_times.size(), in.waypoints.size());
  EXPECT_FALSE(r.trajectory.t.empty());
  ASSERT_TRUE(file_fields(r).contains("incumbent_history"));
  ASSERT_FALSE(file_fields(r)["incumbent_history"].empty());
  EXPECT_NEAR(file_fields(r)["incumbent_history"].back()["energy"].get<double>(), r.energy, 1e-12);
  EXPECT_EQ(file_fields(r)["incumbent_history"].back()["order"].get<std::vector<int>>(), r.order);
  // History strictly improving.
  double last = std::numeric_limits<double>::infinity();
  const nlohmann::json history = file_fields(r)["incumbent_history"];
  for (const auto& h : history) {
    EXPECT_LT(h["energy"].get<double>(), last);
    last = h["energy"].get<double>();
  }
}

// The tree's own search: no incumbent before it, unless the options ask for one.
BranchAndBoundOptions tree_only(int subset_size) {
  BranchAndBoundOptions options;
  options.subset_size = subset_size;
  options.incumbent = BranchAndBoundOptions::IncumbentSource::None;
  return options;
}

Result expect_best_of_all(const Instance& in, const BranchAndBoundOptions& options) {
  const auto energies = all_orders(in);
  auto best = std::min_element(energies.begin(), energies.end(),
                               [](const auto& a, const auto& b) { return a.second < b.second; });
  EXPECT_TRUE(std::isfinite(best->second));

  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run_branch_and_bound(in, options, [](const std::string& line) { std::cout << line << "\n"; });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << in.name << ": " << energies.size() << " orders, best " << best->second << "; bnb " << r.energy
            << ", nodes " << file_fields(r)["nodes"] << ", NLP solves " << r.nlp_solves << ", orders solved "
            << file_fields(r)["orders_solved"] << ", " << seconds << " s\n";
  expect_valid(in, r);
  EXPECT_EQ(r.search, SearchOutcome::Complete);
  EXPECT_NEAR(r.energy, best->second, 1e-3 * best->second);
  // The order is the best one, or one within 0.1% of it (a near tie).
  EXPECT_LE(energies.at(r.order), best->second * (1 + 1e-3));
  EXPECT_NEAR(file_fields(r)["best_bound"].get<double>(), r.energy, 1e-12);
  EXPECT_NEAR(file_fields(r)["gap"].get<double>(), 0.0, 1e-12);
  return r;
}

using Selection = BranchAndBoundOptions::NodeSelection;
using Branching = BranchAndBoundOptions::Branching;
using Bound = BranchAndBoundOptions::Bound;

TEST(BranchAndBound, FourWaypointsExhaustedDepthFirst) {
  BranchAndBoundOptions options = tree_only(2);
  options.node_selection = Selection::DepthFirst;
  expect_best_of_all(test_support::random_instance(7, 4), options);
}

TEST(BranchAndBound, FourWaypointsExhaustedBestBound) {
  BranchAndBoundOptions options = tree_only(2);
  options.node_selection = Selection::BestBound;
  expect_best_of_all(test_support::random_instance(11, 4), options);
}

// Torque limits below what some orders need: their subset solves are infeasible and
// count as +inf in the bound, and the exhausted tree still finds the best feasible order
// of the enumeration.
TEST(BranchAndBound, FourWaypointsWithTorqueLimitsExhausted) {
  Instance in = test_support::random_instance(7, 4);
  const auto free = all_orders(in);
  const auto best = std::min_element(free.begin(), free.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const Result r = solve_fixed_order(in, best->first, FixedOrderOptions{});
  Vec2 peak{0.0, 0.0};
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    peak = {std::max(peak[0], std::abs(r.trajectory.tau1[i])), std::max(peak[1], std::abs(r.trajectory.tau2[i]))};
  in.robot.limits.torque = {0.9 * peak[0], 0.9 * peak[1]};
  const auto limited = all_orders(in);
  const long infeasible = std::count_if(limited.begin(), limited.end(), [](const auto& e) { return !std::isfinite(e.second); });
  std::cout << "torque limits " << in.robot.limits.torque[0] << ", " << in.robot.limits.torque[1] << ": " << infeasible
            << " of " << limited.size() << " orders without a feasible motion\n";
  ASSERT_GT(infeasible, 0);
  ASSERT_LT(infeasible, static_cast<long>(limited.size()));
  const Result b = expect_best_of_all(in, tree_only(2));
  EXPECT_GE(b.energy, best->second);
}

// The continuous assignment relaxation instead of the subset bound (a heuristic bound).
TEST(BranchAndBound, FourWaypointsExhaustedRelaxationMostFractionalDive) {
  BranchAndBoundOptions options = tree_only(2);
  options.bound = Bound::Relaxation;
  options.branching = Branching::MostFractional;
  expect_best_of_all(test_support::random_instance(7, 4), options);
}

// The defaults (root search first, k = 4) with two worker processes: the answer must
// not depend on which solve finishes first.
TEST(BranchAndBound, FiveWaypointsExhaustedDefaultsTwoJobs) {
  BranchAndBoundOptions options;
  options.jobs = 2;
  expect_best_of_all(test_support::random_instance(3, 5), options);
}

// Pruning on the subset bound: the exhausted tree solves fewer NLPs, small ones
// included, than enumerating the 720 orders, and skips most of the orders.
TEST(BranchAndBound, SixWaypointsTreePrunesBelowEnumeration) {
  BranchAndBoundOptions options = tree_only(3);
  options.jobs = 2;
  const Result r = expect_best_of_all(test_support::random_instance(5, 6, 2.0), options);
  EXPECT_LT(r.nlp_solves, 720);
  EXPECT_GT(file_fields(r)["pruned_nodes"].get<long>(), 0);
}

// The multi-start's incumbent is an outside one: the result is another method in tables.
TEST(BranchAndBound, MultistartIncumbentIsItsOwnMethod) {
  const Instance in = test_support::random_instance(7, 4);
  BranchAndBoundOptions options = tree_only(2);
  options.incumbent = BranchAndBoundOptions::IncumbentSource::Multistart;
  const Result r = run_branch_and_bound(in, options);
  EXPECT_EQ(r.method, "bnb+multistart");
  EXPECT_EQ(r.search, SearchOutcome::Complete);
  ASSERT_FALSE(file_fields(r)["incumbent_history"].empty());
  EXPECT_EQ(file_fields(r)["incumbent_history"][0]["source"], "multistart");
}

TEST(BranchAndBound, NodeLimit) {
  const Instance in = test_support::random_instance(7, 5);
  BranchAndBoundOptions options = tree_only(2);
  options.node_limit = 3;
  const Result r = run_branch_and_bound(in, options);
  expect_valid(in, r);
  EXPECT_EQ(r.search, SearchOutcome::NodeLimit);
  EXPECT_EQ(file_fields(r)["nodes"].get<long>(), 3);
  EXPECT_GT(file_fields(r)["open_nodes"].get<long>(), 0);
  ASSERT_TRUE(file_fields(r)["best_bound"].is_number());
  EXPECT_LE(file_fields(r)["best_bound"].get<double>(), r.energy);
  EXPECT_GE(file_fields(r)["gap"].get<double>(), 0.0);
}

// The tree's report survives its file: what report and bnb merge read back is what the
// search wrote, field by field, and a second trip changes nothing.
TEST(BranchAndBound, TheReportReadsBackFromItsFile) {
  const Instance in = test_support::random_instance(7, 5);
  BranchAndBoundOptions options = tree_only(2);
  options.node_limit = 3;
  const Result r = run_branch_and_bound(in, options);
  const auto* wrote = report_as<TreeSearchReport>(r);
  ASSERT_TRUE(wrote && wrote->bnb);
  const Result back = result_from_json(result_to_json(r));
  const auto* read = report_as<TreeSearchReport>(back);
  ASSERT_TRUE(read && read->bnb);
  EXPECT_EQ(read->nodes, wrote->nodes);
  EXPECT_EQ(read->best_bound, wrote->best_bound);
  EXPECT_EQ(read->gap, wrote->gap);
  EXPECT_EQ(read->subset_bound, wrote->subset_bound);
  EXPECT_EQ(read->incumbent_history.size(), wrote->incumbent_history.size());
  EXPECT_EQ(read->bnb->open_nodes, wrote->bnb->open_nodes);
  EXPECT_EQ(read->bnb->tree_nodes, wrote->bnb->tree_nodes);
  EXPECT_EQ(read->bnb->estimate.closed_leaves, wrote->bnb->estimate.closed_leaves);
  EXPECT_EQ(read->bnb->options, wrote->bnb->options);
  EXPECT_EQ(result_to_json(back).dump(), result_to_json(r).dump());
  EXPECT_EQ(back.solver.iterations, r.solver.iterations);
  ASSERT_TRUE(back.solver.mesh && r.solver.mesh);
  EXPECT_EQ(back.solver.mesh->outcome, r.solver.mesh->outcome);
  EXPECT_EQ(back.solver.mesh->passes.size(), r.solver.mesh->passes.size());
}

TEST(BranchAndBound, TimeLimitHoldsInsideTheSearch) {
  const Instance in = test_support::random_instance(3, 5);
  BranchAndBoundOptions options;
  options.time_limit_s = 0.3;
  const Result r = run_branch_and_bound(in, options);
  EXPECT_EQ(r.search, SearchOutcome::TimeLimit);
  std::cout << "0.3 s limit: returned after " << r.wall_time_s << " s\n";
  EXPECT_LT(r.wall_time_s, 0.3 + 5.0);  // a generous bound: the margin is measured, not asserted
  EXPECT_GT(file_fields(r)["open_nodes"].get<long>(), 0);
}

TEST(BranchAndBound, InterruptStopsCleanly) {
  const Instance in = test_support::random_instance(7, 4);
  StopToken stop;  // a caller's own token: nothing else is stopped
  stop.request_stop();
  const Result r = run_branch_and_bound(in, {}, {}, stop);
  EXPECT_FALSE(StopToken::signals().stop_requested());
  EXPECT_EQ(r.search, SearchOutcome::Interrupted);
  EXPECT_EQ(r.status, Status::Interrupted);
  EXPECT_TRUE(r.order.empty());
  EXPECT_EQ(file_fields(r)["nodes"].get<long>(), 0);
  EXPECT_TRUE(file_fields(r)["best_bound"].is_null());
}

TEST(BranchAndBound, OptionsValidated) {
  const Instance in = test_support::random_instance(7, 4);
  auto message = [&](BranchAndBoundOptions o) {
    try {
      run_branch_and_bound(in, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BranchAndBoundOptions o;
  o.time_limit_s = -1;
  EXPECT_NE(message(o).find("time-limit"), std::string::npos);
  o = {};
  o.node_limit = -2;
  EXPECT_NE(message(o).find("node-limit"), std::string::npos);
  o = {};
  o.jobs = -1;  // 0 is all cores
  EXPECT_NE(message(o).find("jobs"), std::string::npos);
  o = {};
  o.setup.segments = 0;
  EXPECT_NE(message(o).find("segment"), std::string::npos);
  o = {};
  o.setup.min_phase_duration = 0;
  EXPECT_NE(message(o).find("phase"), std::string::npos);
}

}  // namespace
}  // namespace multigoal
