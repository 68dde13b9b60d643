#include "heuristic/local_search_worker.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "collocation/transcription.hpp"
#include "heuristic/surrogate_search.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

using nlohmann::json;
using Order = std::vector<int>;

WorkerPool::Handler local_search_worker(const Instance& instance, const LocalSearchOptions& options,
                                        const StopToken& stop) {
  const FixedOrderOptions solve = options.solve;
  // The layout depends only on the number of visits and S, the same for every task.
  auto layout = std::make_shared<std::unique_ptr<FixedOrderTranscription>>();
  // The "surrogate" task's estimates rank neighbours.
  SurrogateOptions surrogate = options.ranking_surrogate_options();
  return [&instance, &options, solve, layout, surrogate, stop](const json& task) -> json {
    if (task.contains("surrogate")) {
      json energies = json::array();
      int evaluations = 0;
      for (const json& order : task["surrogate"]) {
        const SurrogateEstimate e = estimate_energy(instance, order.get<Order>(), surrogate);
        energies.push_back(std::isfinite(e.energy) ? json(e.energy) : json(nullptr));
        evaluations += e.evaluations;
      }
      return {{"energies", energies}, {"evaluations", evaluations}};
    }
    if (task.contains("surrogate_search")) {
      const json& t = task["surrogate_search"];
      const SurrogateSearchResult r = surrogate_search(instance, t.at("start").get<Order>(), options,
                                                       t.at("budget").get<int>(), t.at("seed").get<std::uint64_t>(),
                                                       task.value("deadline", 0.0));
      return {{"order", r.order},
              {"estimate", std::isfinite(r.estimate) ? json(r.estimate) : json(nullptr)},
              {"evaluations", r.evaluations},
              {"out_of_time", r.out_of_time}};
    }
    return solve_reply_to_json(run_solve_task(instance, solve, solve_task_from_json(task), stop, layout.get()));
  };
}

}  // namespace multigoal
