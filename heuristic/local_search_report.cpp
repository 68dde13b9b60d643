#include "heuristic/local_search_report.hpp"

#include <cmath>

#include "solve/result.hpp"  // finite_or_null

namespace multigoal {

using nlohmann::json;

namespace {

json summary_to_json(const StageSummary& s) {
  return {{"status", to_string(s.status)},
          {"energy", has_solution(s.status) ? finite_or_null(s.energy) : json(nullptr)},
          {"order", s.order},
          {"nlp_solves", s.nlp_solves},
          {"wall_time_s", s.wall_time_s}};
}

}  // namespace

std::optional<RecentGain> LocalSearchReport::recent_gain() const {
  const double total = stats.wall_time_s;
  double then = has_solution(paper_faithful.status) ? paper_faithful.energy : std::nan("");
  if (!(total > 0.0) || !std::isfinite(then)) return std::nullopt;
  RecentGain g;
  g.window_s = 0.5 * total;
  double end = then;
  for (const Improvement& i : improvements) {
    if (i.time_s <= total - g.window_s) then = i.energy;
    end = i.energy;
  }
  end = std::min(end, then);
  g.relative_gain = then > 0.0 ? (then - end) / then : 0.0;
  g.per_minute = 1.0 - std::pow(1.0 - g.relative_gain, 60.0 / g.window_s);
  return g;
}

void LocalSearchReport::write_json(json& j) const {
  starts.write_fields(j);
  j["paper_faithful"] = summary_to_json(paper_faithful);
  json list = json::array();
  for (const Improvement& i : improvements) {
    list.push_back({{"time_s", i.time_s},
                    {"energy", i.energy},
                    {"order", i.order},
                    {"move", i.move},
                    {"stage", i.stage},
                    {"nlp_solves", i.nlp_solves},
                    {"surrogate_evaluations", i.surrogate_evaluations}});
    if (i.neighbour_rank > 0) list.back()["neighbour_rank"] = i.neighbour_rank;
  }
  j["improvements"] = std::move(list);
  const LocalSearchStats& s = stats;
  j["local_search"] = {{"nlp_solves", s.nlp_solves},
                       {"orders_solved", s.orders_solved},
                       {"steps", s.steps},
                       {"local_optima", s.local_optima},
                       {"perturbations", s.perturbations},
                       {"stop_reason", s.stop_reason},
                       {"surrogate_evaluations", s.surrogate_evaluations},
                       {"surrogate_time_s", s.surrogate_time_s},
                       {"accepted_ranks", s.accepted_ranks},
                       {"surrogate_search_orders", s.surrogate_search_orders},
                       {"screened_out", s.screened_out},
                       {"surrogate_guesses", s.surrogate_guesses},
                       {"surrogate_pool", s.surrogate_pool},
                       {"wall_time_s", s.wall_time_s},
                       {"options", s.options},
                       {"task_failures", task_failures_to_json(s.task_failures)}};
  if (const std::optional<RecentGain> g = recent_gain())
    j["local_search"]["recent_gain"] = {
        {"window_s", g->window_s}, {"relative_gain", g->relative_gain}, {"per_minute", g->per_minute}};
  j["surrogate_evaluations"] = surrogate_evaluations;
  std::vector<TaskFailure> all = starts.task_failures;
  for (TaskFailure f : s.task_failures) {
    f.stage = "local search";
    all.push_back(std::move(f));
  }
  j["task_failures"] = task_failures_to_json(all);
  if (limits) {
    j["limits"] = {{"unlimited_search", summary_to_json(limits->unlimited_search)},
                   {"starts_solved", limits->starts_solved},
                   {"starts_feasible", limits->starts_feasible},
                   {"starts_infeasible", limits->starts_infeasible}};
  }
}

}  // namespace multigoal
