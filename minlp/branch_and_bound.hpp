#pragma once
// The in-house NLP-based branch-and-bound over the visit order (docs/branch-and-bound.md;
// the MINLP of the assignment variables b_kj in docs/formulation.md, section 4). A node is a
// set of fixings (AssignmentState); node relaxations and orders are solved in worker
// processes; a node whose bound reaches the incumbent is pruned.
//
// Bounds (--bound):
// - subset (default; next-visit branching): subset_bound.hpp. Every order of k of the
//   remaining waypoints after the node's prefix, each a fixed-order NLP; the least is a
//   bound of every completion as far as each NLP reaches its global optimum (the trust
//   every energy of the toolkit rests on). A node with at most k waypoints left is
//   solved exactly by that enumeration.
// - relaxation: the continuous relaxation of AssignmentRelaxation (0 <= b <= 1), warm
//   started from the parent's solution. It is non-convex: a local solve of it is not a
//   lower bound, so pruning on it is a heuristic ("pseudo-optimal", as in the paper).
//
// Branching:
// - next-visit (tailored): the first visit without a waypoint gets one child per
//   waypoint still possible for it, so every node holds a partial order (its prefix).
// - most-fractional (generic, relaxation bound only): the free b_kj closest to 0.5 in the
//   node's relaxation, children b_kj = 1 and b_kj = 0.
// Node selection: depth-first; best-bound; dive (the favourite child of the node just
// expanded when there is one, otherwise the best-bound node: dives from the best node).
// Incumbents from inside the tree: exactly solved nodes, the completion of each node's
// best subset order by cheapest insertion (subset bound), leaves, integral relaxation
// solutions and roundings (relaxation bound); before the tree, optionally a local search
// from the root's completion (root-search, default) or the multi-start heuristic.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "minlp/branch_and_bound_options.hpp"
#include "minlp/tree_certificate.hpp"
#include "model/instance.hpp"
#include "solve/result.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

// The incumbent as a Result (method "bnb", "bnb+multistart" with the multi-start's
// incumbent; from solve_fixed_order: its status is that
// order's solve) with search_outcome complete (tree exhausted), time_limit, node_limit
// or interrupted, and a TreeSearchReport (tree_search_report.hpp), in the file's keys:
// "nodes" (processed: a node's bound or relaxation
// solved, or a leaf's order), "open_nodes", "pruned_nodes" (on their own bound or on
// their parent's), "exact_nodes", "nodes_below_cutoff", "infeasible_nodes",
// "relaxation_failures" (a node whose bound came to nothing), "orders_solved" (distinct
// full orders given to solve_fixed_order by the parent), "best_bound", "gap",
// "root_bound" (subset bound), "bound_note" (what the bound is worth),
// "time_to_incumbent_s" and "incumbent_history" ([{time_s, energy, order, source,
// nodes}]). Without any incumbent the status is that of the way the search ended
// (NotRun, TimeLimit, Interrupted) and order is empty. `log` gets a line on every new
// incumbent, a progress line every log_interval_s and a final line.
//
// "tree_nodes" counts the tree's nodes so far (the root and every child, pruned ones too)
// and "tree_estimate" {nodes, closed_leaves, covered, projected_time_s} how many the whole
// tree has (tree_size_estimate.hpp; a finished tree: its count) and how long it would take
// at the rate so far. "shared_incumbent" {energy, order}: the incumbent file's, when lower
// than the search's own (best_bound and gap are against it). With the subset bound, `certificate` (when given) receives what the
// proof rests on (tree_certificate.hpp), also for a search a limit stopped.
Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log = {},
                            const StopToken& stop_token = StopToken::signals(),
                            TreeCertificate* certificate = nullptr);

}  // namespace multigoal
