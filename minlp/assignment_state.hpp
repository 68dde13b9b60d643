#pragma once
// The branching state of one branch-and-bound node: for every assignment variable b_kj
// (visit k is waypoint j; j indexes waypoints in ascending id order, as in
// AssignmentRelaxation) whether it is free, fixed to 1 or fixed to 0.
//
// Fixing b_kj = 1 implies b_kj' = 0 for j' != j and b_k'j = 0 for k' != k; a row or
// column left with one candidate must take it. propagate() applies both rules until
// nothing changes, so that a node's relaxation gets every implied fixing as a bound and
// an infeasible combination is found without an NLP solve.

#include <optional>
#include <vector>

#include "minlp/assignment_relaxation.hpp"

namespace multigoal {

class AssignmentState {
 public:
  enum Cell : signed char { Free = 0, One = 1, Zero = 2 };

  explicit AssignmentState(int num_waypoints);

  int size() const { return n_; }
  Cell cell(int visit, int waypoint) const { return static_cast<Cell>(cells_[visit * n_ + waypoint]); }
  // Fixes one variable and propagates. Returns false when the state became infeasible
  // (some visit or waypoint has no candidate left, or two ones share a row or column).
  bool fix(int visit, int waypoint, Cell value);
  bool feasible() const { return feasible_; }

  // The waypoint fixed at `visit`, or -1.
  int assigned(int visit) const;
  // The first visit without a waypoint fixed to it, or -1 when every visit has one.
  int first_open_visit() const;
  int num_assigned() const;
  // The waypoint indices in visit order when every visit is assigned.
  std::optional<std::vector<int>> permutation() const;

  // Every fixed cell, as fixings for AssignmentRelaxation.
  std::vector<AssignmentFixing> fixings() const;

  // Plain data, for sending a node to a worker process.
  const std::vector<signed char>& cells() const { return cells_; }
  static AssignmentState from_cells(int num_waypoints, const std::vector<signed char>& cells);

 private:
  bool propagate();

  int n_ = 0;
  std::vector<signed char> cells_;  // row-major (visit, waypoint), values of Cell
  bool feasible_ = true;
};

}  // namespace multigoal
