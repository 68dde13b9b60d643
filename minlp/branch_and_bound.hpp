#pragma once
// The in-house NLP-based branch-and-bound over the assignment variables b_kj
// (formulation.md section 4), on the continuous relaxation of AssignmentRelaxation, in
// the manner of Bonmin's B-BB: a node is a set of fixings (AssignmentState), its
// relaxation is warm-started from its parent's solution and solved by Ipopt in a worker
// process, nodes whose relaxation value reaches the incumbent are pruned.
//
// Branching:
// - next-visit (tailored): the first visit without a waypoint gets one child per
//   waypoint still possible for it, so every node holds a partial order; a node whose
//   order is complete (propagation forces the last visit) is a leaf, solved with
//   solve_fixed_order.
// - most-fractional (generic): the free b_kj closest to 0.5 in the node's relaxation,
//   children b_kj = 1 and b_kj = 0.
// Node selection: depth-first; best-bound; dive (the favourite child of the node just
// expanded when there is one, otherwise the best-bound node: dives from the best node).
// Incumbents: leaves, integral relaxation solutions, the greedy rounding of every
// relaxation (largest b per visit) solved as an order, and optionally the multi-start
// heuristic run first.
//
// The relaxation is non-convex: a local solve of a node is not a lower bound, so
// pruning on it is a heuristic and the result is "pseudo-optimal" (as in the paper).
// "best_bound" and "gap" are relaxation values, never certificates.

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "assignment_relaxation.hpp"
#include "fixed_order_solver.hpp"
#include "instance.hpp"
#include "multistart.hpp"
#include "result.hpp"

namespace multigoal {

struct BranchAndBoundOptions {
  enum class Branching { NextVisit, MostFractional };
  enum class NodeSelection { DepthFirst, BestBound, Dive };
  enum class IncumbentSource { None, Multistart };

  RelaxationSetup setup;     // S and minimum phase duration, for relaxations and orders
  MeshOptions mesh;          // refinement of every order's fixed-order solve
  Branching branching = Branching::NextVisit;
  NodeSelection node_selection = NodeSelection::Dive;
  IncumbentSource incumbent = IncumbentSource::None;
  MultistartOptions multistart;  // when incumbent == Multistart; its time counts against time_limit_s
  double time_limit_s = 0;   // wall clock; 0 = none. Also bounds every NLP solve.
  long node_limit = 0;       // nodes processed; 0 = none
  int jobs = 0;              // worker processes solving node relaxations and orders; 0 = cores
  double log_interval_s = 5; // seconds between progress lines

  // Throws InputError naming the option when a value is out of its range.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;  // jobs as resolved (resolve_jobs)
};
// The setup's options beside its own, the mesh's under "mesh", the multi-start's under
// "multistart" (only its seed on the command line: its jobs, mesh and limits are the
// search's).
const OptionTable<BranchAndBoundOptions>& branch_and_bound_option_table();

const char* to_string(BranchAndBoundOptions::Branching b);
const char* to_string(BranchAndBoundOptions::NodeSelection s);
const char* to_string(BranchAndBoundOptions::IncumbentSource s);

// The incumbent as a Result (method "bnb", from solve_fixed_order; its status is that
// order's solve) with search_outcome complete (tree exhausted), time_limit, node_limit
// or interrupted, and extra fields "nodes", "best_bound", "gap" and "incumbent_history"
// ([{time_s, energy, order, source, nodes}]). "nodes" counts processed nodes (a relaxation solved, or a leaf's order
// solved), not those pruned on their parent's value; "open_nodes", "pruned_nodes",
// "infeasible_nodes", "relaxation_failures" and "orders_solved" (distinct orders given
// to solve_fixed_order) say more. Without any incumbent the status is that of the way
// the search ended (NotRun, TimeLimit, Interrupted) and order is empty. `log` gets a
// line on every new incumbent, a progress line every log_interval_s and a final line.
Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log = {},
                            const StopToken& stop_token = StopToken::signals());

}  // namespace multigoal
