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

#include "base/run_control.hpp"
#include "minlp/bonmin_options.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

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
