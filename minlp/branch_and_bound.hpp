#pragma once
// A first, serial NLP-based branch-and-bound over the visit order (formulation.md
// section 4), on the continuous relaxation of AssignmentRelaxation.
//
// Branching rule "next visit": a node holds a partial order, the first d visits fixed
// (b_{k, j_k} = 1, b_{k, j} = 0 for j != j_k and b_{k', j_k} = 0 for k' != k); its
// children fix visit d to each waypoint not yet used. A node with N - 1 visits fixed is
// a leaf: its completion is unique and is solved with solve_fixed_order.
//
// The relaxation is non-convex: a local solve of a node is not a lower bound, so
// pruning on it is a heuristic and the result is "pseudo-optimal" (as in the paper).
// "best_bound" and "gap" are relaxation values, never certificates.

#include <functional>
#include <string>

#include "assignment_relaxation.hpp"
#include "instance.hpp"
#include "result.hpp"

namespace multigoal {

struct BranchAndBoundOptions {
  RelaxationSetup setup;     // S and minimum phase duration, for relaxations and orders
  double time_limit_s = 0;   // wall clock; 0 = none. Also bounds every NLP solve.
  long node_limit = 0;       // nodes processed; 0 = none
  enum class NodeSelection { DepthFirst, BestBound } node_selection = NodeSelection::DepthFirst;

  // Throws InputError naming the option when a value is out of its range.
  void validate() const;
};

// The incumbent as a Result (method "bnb", from solve_fixed_order), with extra fields
// "nodes", "best_bound", "gap", "termination" ("tree exhausted", "time limit",
// "node limit", "interrupted") and "incumbent_history" ([{time_s, energy, order}]).
// "nodes" counts processed nodes (a relaxation solved, or a leaf's order solved), not
// those discarded on their parent's value; "open_nodes", "pruned_nodes",
// "relaxation_failures" and "orders_solved" (distinct orders given to solve_fixed_order)
// say more. Incumbents come from leaves, integral relaxation solutions and, at every
// node, the greedy rounding of the relaxation's b (largest b_kj per free visit).
// Without any incumbent the status is that of the way the search ended (NotRun,
// TimeLimit, Interrupted) and order is empty. `log` gets a progress line every few
// seconds and a final line.
Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log = {});

}  // namespace multigoal
