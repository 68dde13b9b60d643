// AssignmentState's propagation against enumeration: after any sequence of fixings, the
// state is feasible exactly when some permutation agrees with every fixing made, and
// every cell it fixed by propagation holds in all such permutations.

#include <algorithm>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "heuristic/candidate_orders.hpp"  // SplitMix64
#include "minlp/assignment_state.hpp"

namespace multigoal {
namespace {

struct Decision {
  int visit, waypoint;
  AssignmentState::Cell value;
};

// Permutations (visit -> waypoint) that agree with every decision.
std::vector<std::vector<int>> consistent_permutations(int n, const std::vector<Decision>& decisions) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::vector<std::vector<int>> out;
  do {
    const bool ok = std::all_of(decisions.begin(), decisions.end(), [&](const Decision& d) {
      return (p[d.visit] == d.waypoint) == (d.value == AssignmentState::One);
    });
    if (ok) out.push_back(p);
  } while (std::next_permutation(p.begin(), p.end()));
  return out;
}

TEST(AssignmentState, PropagationAgreesWithEnumeration) {
  SplitMix64 rng(2026);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 4;  // 2..5 waypoints
    AssignmentState state(n);
    std::vector<Decision> decisions;
    const int steps = 1 + static_cast<int>(rng.uniform() * 2 * n);
    for (int s = 0; s < steps && state.feasible(); ++s) {
      const int k = static_cast<int>(rng.uniform() * n), j = static_cast<int>(rng.uniform() * n);
      const auto value = rng.uniform() < 0.3 ? AssignmentState::One : AssignmentState::Zero;
      decisions.push_back({k, j, value});
      state.fix(k, j, value);
    }
    const auto perms = consistent_permutations(n, decisions);
    ASSERT_EQ(state.feasible(), !perms.empty()) << "trial " << trial;
    if (!state.feasible()) continue;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) {
        const auto c = state.cell(k, j);
        for (const auto& p : perms) {
          if (c == AssignmentState::One) {
            EXPECT_EQ(p[k], j) << "trial " << trial;
          }
          if (c == AssignmentState::Zero) {
            EXPECT_NE(p[k], j) << "trial " << trial;
          }
        }
      }
    // A completed state names the one permutation left (propagation need not find every
    // unique completion, that would take a matching, but what it finds must be right).
    if (const auto p = state.permutation()) {
      ASSERT_EQ(perms.size(), 1u) << "trial " << trial;
      EXPECT_EQ(*p, perms[0]);
    }
  }
}

TEST(AssignmentState, NextVisitFixingsCompleteTheLastVisit) {
  AssignmentState state(4);
  EXPECT_TRUE(state.fix(0, 2, AssignmentState::One));
  EXPECT_TRUE(state.fix(1, 0, AssignmentState::One));
  EXPECT_FALSE(state.permutation().has_value());
  EXPECT_EQ(state.first_open_visit(), 2);
  EXPECT_TRUE(state.fix(2, 3, AssignmentState::One));
  const auto p = state.permutation();  // visit 3 can only be waypoint 1
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(*p, (std::vector<int>{2, 0, 3, 1}));
  EXPECT_EQ(state.fixings().size(), 16u);
}

TEST(AssignmentState, RoundTripThroughCells) {
  AssignmentState state(5);
  state.fix(1, 3, AssignmentState::One);
  state.fix(0, 0, AssignmentState::Zero);
  const AssignmentState copy = AssignmentState::from_cells(5, state.cells());
  EXPECT_EQ(copy.cells(), state.cells());
  EXPECT_TRUE(copy.feasible());
}

}  // namespace
}  // namespace multigoal
