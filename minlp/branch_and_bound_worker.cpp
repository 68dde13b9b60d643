#include "minlp/branch_and_bound_worker.hpp"

#include <limits>
#include <string>
#include <vector>

#include "minlp/assignment_state.hpp"
#include "minlp/relaxation_rounding.hpp"
#include "minlp/subset_bound.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/result.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

namespace {
const char* const kSkipped = "time limit reached before it started";
}  // namespace

nlohmann::json run_branch_and_bound_task(const Instance& instance, AssignmentRelaxation& relax, const FixedOrderOptions& fixed,
                        const nlohmann::json& task, const StopToken& stop) {
  const double deadline = task.value("deadline", 0.0);
  if (task.at("kind") == "order") return solve_reply_to_json(run_solve_task(instance, fixed, solve_task_from_json(task), stop));
  if (task.at("kind") == "subset") {
    const SubsetBound b = subset_bound(instance, task.at("prefix").get<std::vector<int>>(),
                                       task.at("subset").get<std::vector<int>>(), fixed, deadline,
                                       task.value("cutoff", -std::numeric_limits<double>::infinity()), stop);
    nlohmann::json reply = {{"value", finite_or_null(b.value)}, {"valid", b.valid},   {"exact", b.exact},
                            {"best_order", b.best_order},        {"solves", b.solves}, {"failures", b.failures},
                            {"stopped", b.stopped}, {"below_cutoff", b.below_cutoff}};
    reply["infeasible"] = b.infeasible;
    if (b.valid) {
      nlohmann::json orders = nlohmann::json::array();
      for (const auto& [order, energy] : b.energies) orders.push_back({order, finite_or_null(energy)});
      reply["orders"] = std::move(orders);
      // +inf (no feasible order starting there) travels as null.
      nlohmann::json least = nlohmann::json::object();
      for (const auto& [id, v] : b.least_by_first) least[std::to_string(id)] = finite_or_null(v);
      reply["least_by_first"] = least;
    }
    if (b.best) reply["best"] = solve_reply_to_json(SolveReply{"", *b.best, b.best_final_x, std::nullopt});
    return reply;
  }
  const int n = relax.num_waypoints();
  const AssignmentState state = AssignmentState::from_cells(n, task.at("cells").get<std::vector<signed char>>());
  relax.set_fixings(state.fixings());
  NlpPoint start;
  if (task.contains("start") && task["start"].is_array()) {
    start.x = task["start"].get<std::vector<double>>();
    for (const AssignmentFixing& f : relax.fixings()) start.x[relax.b_index(f.visit, f.waypoint)] = f.value;
  } else {
    std::vector<int> ids;
    for (int j : completed_order(state)) ids.push_back(relax.waypoint_id(j));
    start.x = relax.initial_point_for_order(ids, AssignmentStart::Uniform);
  }
  NlpOptions nlp;
  if (deadline > 0) {
    nlp.time_limit_s = deadline - monotonic_seconds();
    if (nlp.time_limit_s <= 0) return {{"skipped", kSkipped}};
  }
  const NlpSummary s = solve_nlp(relax, nlp, &start, stop);
  nlohmann::json reply = {{"status", to_string(s.status)}, {"objective", s.objective}, {"iterations", s.iterations}};
  if (has_solution(s.status)) reply["x"] = s.solution.x;
  return reply;
}

}  // namespace multigoal
