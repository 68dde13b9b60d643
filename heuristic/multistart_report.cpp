#include "heuristic/multistart_report.hpp"

#include "solve/result.hpp"  // finite_or_null

namespace multigoal {

using nlohmann::json;

json candidate_to_json(const CandidateRecord& c) {
  json j = {{"rank", c.rank},
            {"order", c.order},
            {"status", to_string(c.status)},
            {"energy", finite_or_null(c.energy)},  // NaN without a solution
            {"solve_time_s", finite_or_null(c.solve_time_s)}};
  if (c.rank > 0) j["turning_angle"] = c.turning_angle;
  if (!c.origin.empty()) j["origin"] = c.origin;
  if (!c.failure.empty()) j["failure"] = c.failure;
  if (c.iterations >= 0) j["iterations"] = c.iterations;
  if (c.inertia_corrections >= 0) j["inertia_corrections"] = c.inertia_corrections;
  if (c.nlp_solves >= 0) j["nlp_solves"] = c.nlp_solves;
  if (c.mesh_passes > 0) {
    j["first_pass_energy"] = finite_or_null(c.first_pass_energy);
    j["mesh_passes"] = c.mesh_passes;
  }
  return j;
}

void MultistartReport::write_fields(json& j) const {
  j["params"] = params;
  j["seed"] = seed;
  j["best_rank"] = best_rank;
  j["candidate_summary"] = {{"segments_found", summary.list.segments_found},
                            {"orders_generated", summary.list.orders_generated},
                            {"distinct_orders", summary.list.distinct_orders},
                            {"evaluated", summary.evaluated},
                            {"infeasible", summary.infeasible},
                            {"unsolved", summary.unsolved}};
  json list = json::array();
  for (const auto& c : candidates) list.push_back(candidate_to_json(c));
  j["candidates"] = std::move(list);
}

void MultistartReport::write_json(json& j) const {
  write_fields(j);
  j["task_failures"] = task_failures_to_json(task_failures);
}

}  // namespace multigoal
