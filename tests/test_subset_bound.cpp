// The subset bound of the branch-and-bound (minlp/subset_bound): checked against every
// completion of every node of fully enumerated trees, each order solved on its own.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "minlp/subset_bound.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::all_orders;
using test_support::least_completion;

// Every prefix of length at most max_length, shorter first.
std::vector<std::vector<int>> all_prefixes(const std::vector<int>& ids, std::size_t max_length) {
  std::vector<std::vector<int>> out{{}};
  for (std::size_t begin = 0; begin < out.size(); ++begin) {
    const std::vector<int> p = out[begin];
    if (p.size() >= max_length) continue;
    for (int id : ids)
      if (std::find(p.begin(), p.end(), id) == p.end()) {
        std::vector<int> longer = p;
        longer.push_back(id);
        out.push_back(longer);
      }
  }
  return out;
}

// The relative amount by which a bound may exceed an energy: both are fixed-order optima
// on meshes refined to a relative tolerance of 1e-5, of two different discretisations
// (the subset's merged phases have fewer segments).
constexpr double kMeshSlack = 1e-4;

// Every node with more than k waypoints left (the bound proper), and with exactly k left
// (the exact case) when check_exact.
void expect_valid_on_every_node(const Instance& in, int k, bool check_exact) {
  const std::map<std::vector<int>, double> energies = all_orders(in);
  std::vector<int> ids;
  for (const auto& w : in.waypoints) ids.push_back(w.id);
  FixedOrderOptions options;
  int nodes = 0, exact = 0;
  double tightest = 0.0;  // largest bound / least completion seen (not exact nodes)
  const std::size_t deepest = ids.size() - static_cast<std::size_t>(k) - (check_exact ? 0 : 1);
  for (const std::vector<int>& prefix : all_prefixes(ids, deepest)) {
    std::vector<int> rest;
    for (int id : ids)
      if (std::find(prefix.begin(), prefix.end(), id) == prefix.end()) rest.push_back(id);
    const Vec2 from = prefix.empty() ? in.start : in.waypoints[in.index_of(prefix.back())].p;
    const std::vector<int> subset = choose_subset(in, from, rest, k);
    const SubsetBound b = subset_bound(in, prefix, subset, options);
    ASSERT_TRUE(b.valid) << "prefix " << format_order(prefix);
    const double least = least_completion(energies, prefix);
    ++nodes;
    EXPECT_LE(b.value, least * (1 + kMeshSlack)) << "prefix " << format_order(prefix);
    // Each child bound (visit that subset waypoint next) against that child's completions.
    for (const auto& [first, value] : b.least_by_first) {
      std::vector<int> child = prefix;
      child.push_back(first);
      EXPECT_LE(value, least_completion(energies, child) * (1 + kMeshSlack)) << "child " << format_order(child);
    }
    if (b.exact) {
      ++exact;
      // The whole subtree enumerated: its best is the best completion, by the same solver.
      EXPECT_NEAR(b.value, least, 1e-9 * least) << "prefix " << format_order(prefix);
      ASSERT_TRUE(b.best.has_value());
      EXPECT_EQ(b.best->order, b.best_order);
      EXPECT_FALSE(b.best_final_x.empty());  // to sample the best from where it is kept
    } else {
      tightest = std::max(tightest, b.value / least);
    }
  }
  std::cout << in.name << ", k = " << k << ": " << nodes << " nodes checked (" << exact
            << " exact), tightest inexact bound " << tightest << " of its least completion\n";
  if (check_exact) {
    EXPECT_GT(exact, 0);
  }
}

TEST(SubsetBound, BelowEveryCompletionOfEveryNodeFiveWaypoints) {
  expect_valid_on_every_node(test_support::random_instance(3, 5), 2, true);
}

TEST(SubsetBound, BelowEveryCompletionOfEveryNodeSixWaypoints) {
  expect_valid_on_every_node(test_support::random_instance(5, 6), 3, false);
}

TEST(SubsetBound, ChoosesTheWaypointsThatLengthenThePathMost) {
  // On a line from start to goal, with one point far off it: that one is chosen first.
  Instance in = test_support::random_instance(1, 4);
  in.start = {1.0, 0.3};
  in.goal = {0.4, 0.3};
  in.waypoints = {{1, {0.9, 0.3}}, {2, {0.7, 0.3}}, {3, {0.5, 0.3}}, {4, {0.7, 0.8}}};
  EXPECT_EQ(choose_subset(in, in.start, {1, 2, 3, 4}, 1), (std::vector<int>{4}));
  EXPECT_EQ(choose_subset(in, in.start, {1, 2, 3, 4}, 9), (std::vector<int>{1, 2, 3, 4}));
}

TEST(SubsetBound, InsertionKeepsThePrefixAndPlacesEachWaypointWhereThePathGrowsLeast) {
  Instance in = test_support::random_instance(1, 4);
  in.start = {1.0, 0.3};
  in.goal = {0.4, 0.3};
  in.waypoints = {{1, {0.9, 0.3}}, {2, {0.7, 0.3}}, {3, {0.5, 0.3}}, {4, {0.7, 0.8}}};
  // Points on the start-goal line go in line order; the prefix (3) is never moved.
  EXPECT_EQ(complete_by_insertion(in, {}, 0, {2, 1, 3}), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(complete_by_insertion(in, {3}, 1, {1, 2}), (std::vector<int>{3, 2, 1}));
}

TEST(SubsetBound, RestrictedInstanceKeepsOnlyTheListedWaypoints) {
  const Instance in = test_support::random_instance(2, 5);
  const Instance sub = instance_restricted_to(in, {in.waypoints[3].id, in.waypoints[1].id});
  ASSERT_EQ(sub.waypoints.size(), 2u);
  EXPECT_EQ(sub.waypoints[0].id, in.waypoints[1].id);
  EXPECT_EQ(sub.waypoints[1].id, in.waypoints[3].id);
  EXPECT_EQ(sub.t_final, in.t_final);
  EXPECT_TRUE(sub.reference_orders.empty());
}

}  // namespace
}  // namespace multigoal
