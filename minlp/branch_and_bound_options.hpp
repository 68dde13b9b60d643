#pragma once
// The options of the in-house branch-and-bound (branch_and_bound.hpp): the record, its
// option table (flags, ranges, JSON keys) and the names of its choices.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "heuristic/local_search_options.hpp"
#include "heuristic/multistart.hpp"
#include "minlp/assignment_relaxation.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"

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
  // The restricted tree is itself floored by a restriction, restriction_levels deep in
  // all, each level's size R * R / N of its instance's N (the same ratio again: 18, 14,
  // 11, 9), each with restriction_share of its own tree's time.
  int restriction_levels = 1;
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

}  // namespace multigoal
