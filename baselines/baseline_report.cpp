#include "baselines/baseline_report.hpp"

#include <cmath>

#include "solve/result.hpp"  // finite_or_null

namespace multigoal {

using nlohmann::json;

void BaselineReport::write_json(json& j) const {
  json info = {{"method", method}, {"path_length", path_length}, {"turning_angle", turning_angle}};
  if (std::isfinite(ordering_time_s)) info["ordering_time_s"] = ordering_time_s;
  if (!objective.empty()) {
    info["objective"] = objective;
    info["objective_value"] = objective_value;
  }
  if (table_bytes) info["table_bytes"] = *table_bytes;
  if (seed) info["seed"] = *seed;
  if (count) info["count"] = *count;
  j["baseline"] = std::move(info);
  j["params"] = params;
  if (!batch) return;
  const OrderBatchRecord& b = *batch;
  j["total"] = b.total;
  j["evaluated"] = b.evaluated;
  j["solved"] = b.solved;
  j["failed"] = b.failed;
  j["task_failures"] = task_failures_to_json(b.task_failures);
  j["not_evaluated"] = b.total - b.evaluated;
  json best = json::array();
  for (const auto& o : b.best_orders) best.push_back({{"order", o.order}, {"energy", o.energy}});
  j["best_orders"] = std::move(best);
  if (b.cut_short)
    j["best_found"] = b.best_found ? json{{"order", b.best_found->order},
                                          {"energy", finite_or_null(b.best_found->energy)},
                                          {"status", to_string(b.best_found->status)}}
                                   : json(nullptr);
  if (b.random) {
    const RandomFloor& f = *b.random;
    json draws = json::array();
    for (const RandomDraw& d : f.draws) {
      json dj = {{"draw", d.draw},           {"order", d.order},
                 {"status", to_string(d.status)}, {"energy", finite_or_null(d.energy)},
                 {"iterations", d.iterations}, {"solve_time_s", d.solve_time_s}};
      if (!d.failure.empty()) dj["failure"] = d.failure;
      draws.push_back(std::move(dj));
    }
    j["random"] = {{"seed", f.seed},
                   {"count", f.count},
                   {"solved", f.solved},
                   {"failed", f.failed},
                   {"best", finite_or_null(f.best)},
                   {"median", finite_or_null(f.median)},
                   {"worst", finite_or_null(f.worst)},
                   {"draws", std::move(draws)}};
  }
}

}  // namespace multigoal
