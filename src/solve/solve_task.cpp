#include "solve/solve_task.hpp"

#include <cmath>
#include <utility>

#include "collocation/warm_start.hpp"

namespace multigoal {

namespace {

// Samples of the trajectory a reply carries: the parent samples the result it keeps.
constexpr int kReplySamples = 2;

using nlohmann::json;

json point_to_json(const NlpPoint& p) {
  return {{"x", p.x}, {"z_lower", p.z_lower}, {"z_upper", p.z_upper}, {"multipliers", p.multipliers}};
}

NlpPoint point_from_json(const json& j) {
  NlpPoint p;
  p.x = j.at("x").get<std::vector<double>>();
  p.z_lower = j.at("z_lower").get<std::vector<double>>();
  p.z_upper = j.at("z_upper").get<std::vector<double>>();
  p.multipliers = j.at("multipliers").get<std::vector<double>>();
  return p;
}

// JSON has no infinity: +inf travels as null, -inf as "never".
json threshold_to_json(double v) {
  if (std::isinf(v)) return v > 0 ? json(nullptr) : json("never");
  return v;
}

double threshold_from_json(const json& j) {
  if (j.is_null()) return std::numeric_limits<double>::infinity();
  if (j.is_string()) return -std::numeric_limits<double>::infinity();
  return j.get<double>();
}

}  // namespace

json solve_task_to_json(const SolveTask& task) {
  json j = {{"order", task.order},
            {"deadline", task.deadline},
            {"final_x_if_at_most", threshold_to_json(task.final_x_if_at_most)},
            {"want_point", task.want_point}};
  if (task.guess) j["guess"] = to_string(*task.guess);
  if (task.base) {
    j["base_order"] = task.base_order;
    j["base"] = point_to_json(*task.base);
    j["warm_duals"] = task.warm_duals;
  }
  return j;
}

SolveTask solve_task_from_json(const json& j) {
  SolveTask task;
  task.order = j.at("order").get<std::vector<int>>();
  task.deadline = j.at("deadline").get<double>();
  task.final_x_if_at_most = threshold_from_json(j.at("final_x_if_at_most"));
  task.want_point = j.at("want_point").get<bool>();
  if (j.contains("guess"))
    task.guess = j["guess"] == to_string(DurationGuess::Spline) ? DurationGuess::Spline : DurationGuess::Surrogate;
  if (j.contains("base")) {
    task.base_order = j.at("base_order").get<std::vector<int>>();
    task.base = point_from_json(j["base"]);
    task.warm_duals = j.at("warm_duals").get<bool>();
  }
  return task;
}

json solve_reply_to_json(const SolveReply& reply) {
  if (!reply.skipped.empty()) return {{"skipped", reply.skipped}};
  json result = result_to_json(reply.result);
  result.erase("instance");
  json j = {{"result", std::move(result)}};
  if (!reply.final_x.empty()) j["final_x"] = reply.final_x;
  if (reply.point) j["point"] = point_to_json(*reply.point);
  return j;
}

SolveReply solve_reply_from_json(const json& j, const Instance& instance) {
  SolveReply reply;
  if (j.contains("skipped")) {
    reply.skipped = j["skipped"].get<std::string>();
    return reply;
  }
  reply.result = result_from_json(j.at("result"), instance);
  if (j.contains("final_x")) reply.final_x = j["final_x"].get<std::vector<double>>();
  if (j.contains("point")) reply.point = point_from_json(j["point"]);
  return reply;
}

SolveReply run_solve_task(const Instance& instance, const FixedOrderOptions& options, const SolveTask& task,
                          const StopToken& stop, std::unique_ptr<FixedOrderTranscription>* layout) {
  SolveReply reply;
  FixedOrderOptions o = options;
  if (!limit_to_deadline(o, task.deadline)) {
    reply.skipped = "time limit reached before it started";
    return reply;
  }
  o.samples = kReplySamples;
  NlpPoint start;
  if (task.base) {
    std::unique_ptr<FixedOrderTranscription> own;
    std::unique_ptr<FixedOrderTranscription>& kept = layout ? *layout : own;
    if (!kept) kept = std::make_unique<FixedOrderTranscription>(fixed_order_setup(instance, task.order, o));
    if (task.warm_duals) {
      start = warm_start_point(*kept, task.base_order, *task.base, task.order);
      o.nlp.warm_start = true;
    } else {
      start.x = warm_start_guess(*kept, task.base_order, task.base->x, task.order);
    }
  } else if (task.guess) {
    o.guess = *task.guess;
  }
  NlpPoint solution;
  std::vector<double> final_x;
  reply.result = solve_fixed_order(instance, task.order, o, task.base ? &start : nullptr,
                                   task.want_point ? &solution : nullptr, &final_x, stop);
  if (has_solution(reply.result.status)) {
    if (reply.result.energy <= task.final_x_if_at_most) reply.final_x = std::move(final_x);
    if (task.want_point) reply.point = std::move(solution);
  }
  return reply;
}

Result keep_solution(const Instance& instance, const FixedOrderOptions& options, SolveReply&& reply) {
  Result r = std::move(reply.result);
  r.instance = instance;
  if (has_solution(r.status) && !reply.final_x.empty()) sample_solution(instance, options, reply.final_x, r);
  return r;
}

}  // namespace multigoal
