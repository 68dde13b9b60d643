#include "solve/tree_search_report.hpp"

#include <cmath>

#include "base/input_error.hpp"
#include "base/json_fields.hpp"
#include "solve/result.hpp"  // finite_or_null

namespace multigoal {

using nlohmann::json;

namespace {

json incumbent_to_json(const IncumbentRecord& r) {
  json j = {{"time_s", r.time_s}, {"energy", finite_or_null(r.energy)}, {"order", r.order}};
  if (!r.source.empty()) j["source"] = r.source;
  if (r.nodes >= 0) j["nodes"] = r.nodes;
  return j;
}

IncumbentRecord incumbent_from_json(const JsonFields& f) {
  f.known({"time_s", "energy", "order", "source", "nodes"});
  IncumbentRecord r;
  f.get("time_s", r.time_s);
  f.get("energy", r.energy);
  f.get("order", r.order);
  f.get("source", r.source);
  f.get("nodes", r.nodes);
  return r;
}

}  // namespace

bool is_tree_search_method(const std::string& method) {
  return method == "bnb" || method == "bnb+multistart" || method == "bonmin";
}

void TreeSearchReport::write_json(json& j) const {
  if (nodes) j["nodes"] = *nodes;
  else j["nodes"] = nullptr;
  j["best_bound"] = finite_or_null(best_bound);
  j["gap"] = finite_or_null(gap);
  j["time_to_incumbent_s"] = finite_or_null(time_to_incumbent_s);
  json history = json::array();
  for (const auto& r : incumbent_history) history.push_back(incumbent_to_json(r));
  j["incumbent_history"] = history;
  if (bnb) {
    const BnbTreeRecord& t = *bnb;
    j["task_failures"] = task_failures_to_json(t.task_failures);
    j["open_nodes"] = t.open_nodes;
    j["pruned_nodes"] = t.pruned_nodes;
    j["infeasible_nodes"] = t.infeasible_nodes;
    j["relaxation_failures"] = t.relaxation_failures;
    j["exact_nodes"] = t.exact_nodes;
    j["nodes_below_cutoff"] = t.nodes_below_cutoff;
    j["orders_solved"] = t.orders_solved;
    if (subset_bound) j["root_bound"] = finite_or_null(t.root_bound);
    j["tree_nodes"] = t.tree_nodes;
    if (t.shared_incumbent) j["shared_incumbent"] = {{"energy", t.shared_incumbent->energy}, {"order", t.shared_incumbent->order}};
    if (!t.restriction.is_null()) j["restriction"] = t.restriction;
    j["tree_estimate"] = {{"nodes", finite_or_null(t.estimate.nodes)},
                          {"closed_leaves", t.estimate.closed_leaves},
                          {"covered", t.estimate.covered},
                          {"projected_time_s", finite_or_null(t.estimate.projected_time_s)}};
    j["bound_note"] = t.bound_note;
    j["options"] = t.options;
  }
  if (bonmin) {
    j["bonmin"] = bonmin->reply;
    j["params"] = bonmin->params;
  }
}

TreeSearchReport tree_search_report_from_json(const json& j) {
  // The result's own keys are read by result_from_json; these are the report's.
  const JsonFields f(j, "result: ");
  TreeSearchReport r;
  if (f.has("nodes") && !j.at("nodes").is_null()) {
    const std::optional<long> count = json_count(j.at("nodes"));
    if (!count) f.wrong("nodes", "a count or null");
    r.nodes = *count;
  }
  r.best_bound = r.gap = r.time_to_incumbent_s = std::nan("");
  f.get("best_bound", r.best_bound);
  f.get("gap", r.gap);
  f.get("time_to_incumbent_s", r.time_to_incumbent_s);
  if (f.has("incumbent_history"))
    for (const json& e : f.array("incumbent_history"))
      r.incumbent_history.push_back(incumbent_from_json(JsonFields(e, "result: incumbent_history[].")));
  const bool is_bonmin = j.value("method", std::string()) == "bonmin";
  if (is_bonmin) {
    BonminRecord b;
    if (f.has("bonmin")) b.reply = f.object("bonmin");
    if (f.has("params")) b.params = f.object("params");
    r.bonmin = std::move(b);
    return r;
  }
  BnbTreeRecord t;
  if (f.has("task_failures")) t.task_failures = task_failures_from_json(f.object("task_failures"));
  f.get("open_nodes", t.open_nodes);
  f.get("pruned_nodes", t.pruned_nodes);
  f.get("infeasible_nodes", t.infeasible_nodes);
  f.get("relaxation_failures", t.relaxation_failures);
  f.get("exact_nodes", t.exact_nodes);
  f.get("nodes_below_cutoff", t.nodes_below_cutoff);
  f.get("orders_solved", t.orders_solved);
  t.root_bound = std::nan("");
  f.get("root_bound", t.root_bound);
  f.get("tree_nodes", t.tree_nodes);
  if (f.has("shared_incumbent")) {
    const JsonFields s = f.fields("shared_incumbent");
    s.known({"energy", "order"});
    IncumbentRecord shared;
    s.get("energy", shared.energy);
    s.get("order", shared.order);
    t.shared_incumbent = shared;
  }
  if (f.has("restriction")) t.restriction = f.object("restriction");
  if (f.has("tree_estimate")) {
    const JsonFields e = f.fields("tree_estimate");
    e.known({"nodes", "closed_leaves", "covered", "projected_time_s"});
    t.estimate.nodes = t.estimate.projected_time_s = std::nan("");
    e.get("nodes", t.estimate.nodes);
    e.get("closed_leaves", t.estimate.closed_leaves);
    e.get("covered", t.estimate.covered);
    e.get("projected_time_s", t.estimate.projected_time_s);
  }
  f.get("bound_note", t.bound_note);
  if (f.has("options")) t.options = f.object("options");
  const auto bound = t.options.find("bound");
  r.subset_bound = bound != t.options.end() && bound->is_string() && bound->get<std::string>() == "subset";
  r.bnb = std::move(t);
  return r;
}

}  // namespace multigoal
