#pragma once
// What a worker process of the branch-and-bound does with one task: solve an order
// ("order"), bound a node by its subset enumeration ("subset"), or solve a node's
// assignment relaxation (the tasks without a kind of those two).

#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "minlp/assignment_relaxation.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {

// The reply: {"skipped": why} when the task's deadline passed before it started;
// otherwise an order's SolveReply (solve_task.hpp; the task is a SolveTask with kind
// "order"), the subset bound's value, validity, energies and best
// order, or the relaxation's status, objective and solution.
nlohmann::json run_branch_and_bound_task(const Instance& instance, AssignmentRelaxation& relax,
                                         const FixedOrderOptions& fixed, const nlohmann::json& task,
                                         const StopToken& stop);

}  // namespace multigoal
