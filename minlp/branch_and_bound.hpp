#pragma once
// The in-house NLP-based branch-and-bound over the visit order (docs/branch-and-bound.md;
// the MINLP of the assignment variables b_kj in the README's "Formulation"). A node is a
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

#include "assignment_relaxation.hpp"
#include "fixed_order_solver.hpp"
#include "instance.hpp"
#include "local_search_options.hpp"
#include "multistart.hpp"
#include "result.hpp"
#include "tree_certificate.hpp"

namespace multigoal {

struct BranchAndBoundOptions {
  enum class Branching { NextVisit, MostFractional };
  enum class NodeSelection { DepthFirst, BestBound, Dive };
  enum class Bound { Subset, Relaxation };
  enum class IncumbentSource { None, RootSearch, Multistart };

  RelaxationSetup setup;     // S and minimum phase duration, for relaxations and orders
  MeshOptions mesh;          // refinement of every order's fixed-order solve
  Bound bound = Bound::Subset;
  int subset_size = 4;       // k of the subset bound
  int root_subset_size = 0;  // k at the root (its k! solves are paid once); 0 = subset_size
  // On: a node's subset enumeration ends at the first order below the pruning level (the
  // node cannot be pruned; its children keep the parent's bound), one solve instead of k!
  // for a node that must be branched anyway. Off (default): every enumeration is whole,
  // which also bounds each child that visits a subset waypoint next (least_by_first):
  // on random-8-seed1 45 nodes and 1258 solves against 87 and 2005.
  bool subset_cutoff = false;
  // The restriction bound (restriction_bound.hpp): before the tree, a tree on the instance
  // restricted to restriction_size waypoints (chosen from the incumbent found before the
  // tree: the root search's or the multi-start's) runs for
  // restriction_share of the time left; its leaves floor every node's bound. 0 = off.
  int restriction_size = 0;
  double restriction_share = 0.4;
  // A node is pruned when its bound is at least incumbent * (1 - prune_tolerance): the
  // gap of a completed search is at most this, relative.
  double prune_tolerance = 1e-4;
  Branching branching = Branching::NextVisit;
  NodeSelection node_selection = NodeSelection::BestBound;
  IncumbentSource incumbent = IncumbentSource::RootSearch;
  MultistartOptions multistart;  // when incumbent == Multistart; its time counts against time_limit_s
  // When incumbent == RootSearch: the order improvement of the heuristic (local_search.hpp)
  // from the root's completion, the tree's own. Its time limit is its own rule, at most
  // half of time_limit_s; its mesh, jobs and solve options are the search's.
  LocalSearchOptions root_search;
  double time_limit_s = 0;   // wall clock; 0 = none. Also bounds every NLP solve.
  long node_limit = 0;       // nodes processed; 0 = none
  // The search stops (outcome node_limit) once this many nodes are open, leaving them in
  // the certificate: the ramp-up that splits a tree into parts (tree_on_slurm.hpp). 0 = none.
  long open_limit = 0;
  // Only these parts of the tree (prefixes of waypoint ids, none extending another) are
  // searched; empty: the whole tree. Not in the option table: `bnb --subtree`.
  std::vector<std::vector<int>> subtrees;
  // A file of the best order shared with other searches (shared_incumbent.hpp): its order
  // is solved at the start as an incumbent, a lower energy written there by another
  // search while this one runs prunes here too, and every new incumbent is offered to it.
  std::string incumbent_file;
  int jobs = 0;              // worker processes solving node relaxations and orders; 0 = cores
  double log_interval_s = 5; // seconds between progress lines

  // Throws InputError naming the option when a value is out of its range.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;  // jobs as resolved (resolve_jobs); "subtrees" when given
};
// The setup's options beside its own, the mesh's under "mesh", the multi-start's under
// "multistart" (only its seed on the command line: its jobs, mesh and limits are the
// search's).
const OptionTable<BranchAndBoundOptions>& branch_and_bound_option_table();

const char* to_string(BranchAndBoundOptions::Branching b);
const char* to_string(BranchAndBoundOptions::NodeSelection s);
const char* to_string(BranchAndBoundOptions::IncumbentSource s);
const char* to_string(BranchAndBoundOptions::Bound b);

// The incumbent as a Result (method "bnb", "bnb+multistart" with the multi-start's
// incumbent; from solve_fixed_order: its status is that
// order's solve) with search_outcome complete (tree exhausted), time_limit, node_limit
// or interrupted, and extra fields "nodes" (processed: a node's bound or relaxation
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
