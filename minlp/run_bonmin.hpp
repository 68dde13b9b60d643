#pragma once
// The real Bonmin (Debian's 1.8.9, C++ TMINLP API) on the MINLP of
// docs/formulation.md, section 4, the same AssignmentRelaxation the in-house branch-and-bound uses: an
// outside reference for it.
//
// Bonmin runs in a worker process (WorkerPool): Ipopt is not thread-safe here, Bonmin
// checks its own time limit only between nodes and on CPU time, and some of its paths
// abort the process (Cbc assertions). The parent keeps a wall-clock guard on the worker
// and receives every new incumbent (and, at most once a second, the node count and
// bound) while Bonmin runs, so that a time limit, a crash or SIGINT still leaves the
// best order known. The best order is then re-solved with solve_fixed_order and
// reported in the core contract.
//
// Incumbents are read from Cbc's events (a node done, a solution found): each is
// stamped with the time of the event that first showed it, so one found by a heuristic
// inside the root node carries the time the root ended.
//
// The relaxation is non-convex: Bonmin's "optimal" and its best bound are those of a
// local NLP-based search, never certificates (docs/formulation.md, section 4).

#include <functional>
#include <string>
#include <vector>

#include "minlp/assignment_relaxation.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

struct BonminOptions {
  // Bonmin's own names: B-BB (NLP branch-and-bound), B-Hyb, B-OA, B-QG, B-iFP, B-Ecp. All
  // but B-BB rely on outer approximation, which assumes convexity; on this problem they
  // may fail or return wrong "optimal" orders, and the result says what they returned.
  std::string algorithm = "B-BB";
  double time_limit_s = 0.0;  // wall clock for Bonmin's search; 0 = none. bonmin.time_limit too.
  long node_limit = 0;        // bonmin.node_limit; 0 = none
  RelaxationSetup setup;      // S and minimum phase duration, as for the in-house search
  MeshOptions mesh;           // refinement of the re-solve of Bonmin's best order
  // bonmin.variable_selection. Bonmin's default, strong-branching, spent 373 s at the
  // root of LIN-12A in an independent run (most-fractional: 7 s), so it is not ours.
  std::string variable_selection = "most-fractional";
  // Starting point of the root NLP: the spline guess along this order (waypoint ids;
  // empty = ascending ids), b as start_assignment says.
  std::vector<int> start_order;
  AssignmentStart start_assignment = AssignmentStart::Uniform;
  // bonmin.cutoff: nodes whose relaxation value reaches it are pruned, so only better
  // orders are found (e.g. the heuristic's energy); 0 = none.
  double cutoff = 0.0;
  // Bonmin's primal heuristics: as Bonmin sets them for the algorithm (for B-BB the
  // NLP feasibility pump and the MIP-fractional dive, at the root), or none. On the
  // 12-waypoint instances the pump alone can take minutes before the first node.
  enum class Heuristics { BonminDefault, None } heuristics = Heuristics::BonminDefault;
  bool bonmin_log = true;  // Bonmin's own log lines (its stdout) go to stderr; else nowhere

  // Throws InputError naming the option when a value is out of its range.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};
// The setup's options beside its own, the mesh's under "mesh". Not in it: start_order
// (a visit order, checked against the instance) and bonmin_log (the command line's
// --quiet).
const OptionTable<BonminOptions>& bonmin_option_table();

// The names accepted for BonminOptions::algorithm and ::variable_selection.
const std::vector<std::string>& bonmin_algorithms();
const std::vector<std::string>& bonmin_variable_selections();
const char* to_string(BonminOptions::Heuristics heuristics);

// Runs Bonmin and returns a Result with method "bonmin": order, energy, trajectory and
// status are those of solve_fixed_order on Bonmin's best order. Extra fields:
//   "bonmin": {"algorithm", "status" (Bonmin's TMINLP return: success, infeasible,
//     limit_exceeded, user_interrupt, minlp_error, ... or none when the worker gave no
//     answer), "mip_status" (FeasibleOptimal, ProvenInfeasible, Feasible, ...),
//     "objective" (Bonmin's value of its best point), "best_bound", "root_relaxation",
//     "nodes", "nlp_calls", "wall_time_s", "stopped_by", "worker_failure", "error",
//     "options" (every Bonmin and Ipopt option set), "incumbent_history"
//     [{time_s, objective, order, nodes}]}; values Bonmin did not report are null;
//   "nodes", "best_bound", "gap", "time_to_incumbent_s" and
//     "incumbent_history" [{time_s, energy, order}] as the in-house search reports them
//     ("energy" there is Bonmin's objective for that order, "best_bound" and "gap" are
//     Bonmin's, relaxation values, not certificates).
// search_outcome: complete (Bonmin's tree ended), time_limit, node_limit, solver_limit
// (a limit of Bonmin's own, not one of ours), interrupted or failed.
// Without an order the status says why (time_limit, iteration_limit for the node limit
// or a limit of Bonmin's own, infeasible when its tree ended without one, interrupted,
// numerical_failure when Bonmin failed or its process died), energy is null. After
// SIGINT the order known so far is reported, not re-solved, with status interrupted.
// `log` receives a line per new incumbent and a final line. Throws InputError on bad
// options, before starting anything.
Result run_bonmin(const Instance& instance, const BonminOptions& options,
                  const std::function<void(const std::string&)>& log = {},
                  const StopToken& stop = StopToken::signals());

}  // namespace multigoal
