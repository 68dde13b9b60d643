// The restriction bound of the branch-and-bound (minlp/restriction_bound): the leaves of
// a tree searched on the instance restricted to some of its waypoints, stopped early or
// exhausted, bound every completion of every prefix of the full instance (checked
// against all 720 orders of a 6-waypoint instance, each solved on its own), and a full
// tree floored by them still finds the best order.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "minlp/branch_and_bound.hpp"
#include "minlp/restriction_bound.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::all_orders;
using test_support::least_completion;

// Both sides are fixed-order optima on meshes refined to 1e-5 (docs/numerics.md, Mesh refinement),
// of different discretisations.
constexpr double kMeshSlack = 1e-4;

const Instance& instance() {
  static const Instance in = test_support::random_instance(5, 6, 2.0);
  return in;
}

const std::map<std::vector<int>, double>& energies() {
  static const std::map<std::vector<int>, double> e = all_orders(instance());
  return e;
}

std::vector<int> best_order() {
  return std::min_element(energies().begin(), energies().end(),
                          [](const auto& a, const auto& b) { return a.second < b.second; })->first;
}

// Every prefix of every order, the empty one included, checked against its completions.
void expect_below_every_completion(const RestrictionBound& bound, const char* what) {
  int prefixes = 0, above_root = 0;
  double tightest = 0.0;
  for (const auto& [order, energy] : energies())
    for (std::size_t k = 0; k <= order.size(); ++k) {
      const std::vector<int> prefix(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k));
      const double floor = bound.at(prefix), least = least_completion(energies(), prefix);
      ++prefixes;
      ASSERT_LE(floor, least * (1 + kMeshSlack)) << what << ": prefix " << format_order(prefix);
      if (floor > bound.root()) ++above_root;
      if (std::isfinite(floor)) tightest = std::max(tightest, floor / least);
    }
  std::cout << what << ": root floor " << bound.root() << " (best order " << energies().at(best_order()) << "), "
            << above_root << " of " << prefixes << " prefixes above it, tightest " << tightest << "\n";
  EXPECT_GT(bound.root(), 0.0);
  EXPECT_GT(above_root, 0);  // deeper prefixes get more than the root's floor
}

TEST(RestrictionBound, ChoosesByBackwardEliminationFromTheOrder) {
  const std::vector<int> kept = choose_restriction(instance(), best_order(), 4, SurrogateOptions{});
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  for (int id : kept) EXPECT_GE(instance().index_of(id), 0);
}

TEST(RestrictionBound, LeavesOfAStoppedOrExhaustedRestrictedTreeBoundEveryPrefix) {
  const std::vector<int> kept = choose_restriction(instance(), best_order(), 4, SurrogateOptions{});
  const Instance restricted = instance_restricted_to(instance(), kept);
  BranchAndBoundOptions options;
  options.subset_size = 2;
  options.incumbent = BranchAndBoundOptions::IncumbentSource::None;
  for (long node_limit : {2L, 0L}) {
    options.node_limit = node_limit;
    TreeCertificate tree;
    const Result r = run_branch_and_bound(restricted, options, {}, StopToken::signals(), &tree);
    EXPECT_EQ(r.search, node_limit ? SearchOutcome::NodeLimit : SearchOutcome::Complete);
    expect_below_every_completion(RestrictionBound(tree), node_limit ? "stopped restricted tree" : "exhausted restricted tree");
  }
}

TEST(RestrictionBound, FlooredTreeStillFindsTheBestOrder) {
  BranchAndBoundOptions options;
  options.subset_size = 2;
  options.restriction_size = 4;
  options.jobs = 2;
  const Result r = run_branch_and_bound(instance(), options);
  ASSERT_EQ(r.search, SearchOutcome::Complete);
  ASSERT_TRUE(file_fields(r).contains("restriction"));
  EXPECT_EQ(file_fields(r)["restriction"]["waypoints"].size(), 4u);
  EXPECT_LE(energies().at(r.order), energies().at(best_order()) * (1 + 1e-3));
  EXPECT_NEAR(r.energy, energies().at(best_order()), 1e-3 * r.energy);
}

}  // namespace
}  // namespace multigoal
