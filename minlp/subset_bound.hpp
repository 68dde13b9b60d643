#pragma once
// The subset relaxation of a branch-and-bound node (docs/branch-and-bound.md, "The subset bound").
//
// A node fixes the first visits (its prefix). Every completion of it passes through the
// prefix and then through every remaining waypoint, so in particular through any subset
// K of them, in some order. Its trajectory is therefore feasible for the fixed-order
// problem of the smaller instance "prefix, then K in that order": same robot, start,
// goal and final time, the phases between two visits of K merged (each still at least
// the minimum phase duration). Hence
//
//     J(completion) >= min over the orders pi of K of J*(prefix + pi)
//
// with J* the fixed-order optimum. The bound is as valid as each J* is a global optimum:
// the same trust every energy of the toolkit rests on (the fixed-order NLP solved
// locally from the surrogate guess, on a refined mesh). It is a bound of the continuous
// problem; a mesh error of the order of the mesh tolerance may separate it from the
// discretised completions' energies. When K is every remaining waypoint the relaxation
// is the node's whole subtree: its minimum is the subtree's best order.
//
// K is chosen to make the bound strong without solving anything: greedily, the waypoint
// that lengthens most the shortest path from the prefix's last point through K to the
// goal (energy grows with the distance to cover in the time left).

#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "base/run_control.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

// Up to k of `remaining` (ids), chosen greedily as above, from `from` (the prefix's last
// point, or the start) to the instance's goal. All of them when k >= remaining.size().
std::vector<int> choose_subset(const Instance& instance, const Vec2& from, const std::vector<int>& remaining, int k);

// `skeleton` (ids, the prefix first) with `missing` inserted one by one after position
// `fixed_visits`, each where it lengthens the path from start to goal least.
std::vector<int> complete_by_insertion(const Instance& instance, std::vector<int> skeleton, int fixed_visits,
                                       const std::vector<int>& missing);

struct SubsetBound {
  // min over the orders of the subset, valid only when every one was solved accurately
  double value = 0.0;
  bool valid = false;
  bool exact = false;          // the subset was every remaining waypoint
  std::vector<int> best_order; // the prefix, then the subset's order of least energy
  int solves = 0;              // fixed-order solves (subset orders solved)
  int failures = 0;            // of them, not accurate (then valid is false)
  // Of them, infeasible (joint limits): +inf in the minimum; a bound of +inf (valid) when
  // every order of the subset is. Trusted as far as the NLP's word on infeasibility.
  int infeasible = 0;
  bool stopped = false;        // the stop token or the deadline cut the enumeration short
  bool below_cutoff = false;   // an order of the subset came below the cutoff: enumeration ended
  // When exact: the best order solved (two trajectory samples) and its last pass's primal
  // point, to sample it from where it is kept (keep_solution).
  std::optional<Result> best;
  std::vector<double> best_final_x;
  // For each waypoint of the subset (id), the least energy of the orders that visit it
  // first: when valid, a bound of the child node that visits it next, at no extra cost.
  std::map<int, double> least_by_first;
  // Each order of the subset solved accurately or found infeasible (+inf), and its
  // energy: what the bound is the least of, for a certificate.
  std::vector<std::pair<std::vector<int>, double>> energies;
};

// Solves every order of `subset` after `prefix` (ids of instance), each by
// solve_fixed_order on instance_restricted_to(prefix + subset), the subset as listed
// first, then the others in lexicographic order. `deadline` (monotonic_seconds, 0 =
// none) bounds each solve; a solve it or `stop` cuts short ends the enumeration with
// stopped = true and valid = false.
//
// `cutoff`: unless the subset is every remaining waypoint, the enumeration ends at the
// first order whose energy is below it (below_cutoff, valid false): a branch-and-bound
// prunes only on a bound at its incumbent, so the least value is not needed there, and a
// node that cannot be pruned then costs one solve instead of k!.
SubsetBound subset_bound(const Instance& instance, const std::vector<int>& prefix, const std::vector<int>& subset,
                         const FixedOrderOptions& options, double deadline = 0.0,
                         double cutoff = -std::numeric_limits<double>::infinity(),
                         const StopToken& stop = StopToken::signals());

}  // namespace multigoal
