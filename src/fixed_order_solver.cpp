#include "fixed_order_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "transcription.hpp"

namespace multigoal {

void FixedOrderOptions::validate(const Instance& instance) const {
  if (segments < 1 || segments > 64) throw InputError("segments must be in [1, 64], got " + std::to_string(segments));
  if (samples < 2 || samples > 1000000)
    throw InputError("samples must be in [2, 1000000], got " + std::to_string(samples));
  const int phases = static_cast<int>(instance.waypoints.size()) + 1;
  if (!(min_phase_duration > 0.0) || !(min_phase_duration * phases < instance.t_final))
    throw InputError("min_phase_duration must be > 0 and below t_final / phases = " +
                     std::to_string(instance.t_final / phases) + ", got " + std::to_string(min_phase_duration));
  nlp.validate();
}

nlohmann::json FixedOrderOptions::to_json() const {
  return {{"segments", segments},
          {"min_phase_duration", min_phase_duration},
          {"samples", samples},
          {"tolerance", nlp.tolerance},
          {"acceptable_tolerance", nlp.acceptable_tolerance},
          {"max_iterations", nlp.max_iterations},
          {"time_limit_s", nlp.time_limit_s},
          {"exact_hessian", nlp.exact_hessian}};
}

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool limit_to_deadline(FixedOrderOptions& options, double deadline) {
  if (deadline <= 0) return true;
  const double left = deadline - monotonic_seconds();
  if (left <= 0) return false;
  options.nlp.time_limit_s = options.nlp.time_limit_s > 0 ? std::min(options.nlp.time_limit_s, left) : left;
  return true;
}

TranscriptionSetup fixed_order_setup(const Instance& instance, const std::vector<int>& order,
                                     const FixedOrderOptions& options) {
  const RobotModel robot(instance.robot);
  TranscriptionSetup setup;
  setup.robot = instance.robot;
  setup.start_q = robot.inverse_kinematics(instance.start, instance.elbow).value();  // validated reachable
  setup.elbow = instance.elbow;
  for (int id : order) setup.visit_points.push_back(instance.waypoints[instance.index_of(id)].p);
  setup.goal = instance.goal;
  setup.t_final = instance.t_final;
  setup.segments = options.segments;
  setup.min_phase_duration = options.min_phase_duration;
  return setup;
}

Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options) {
  return solve_fixed_order(instance, order, options, nullptr, nullptr);
}

Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const NlpPoint* start, NlpPoint* solution) {
  const auto began = std::chrono::steady_clock::now();
  check_visit_order(instance, order);
  options.validate(instance);
  const FixedOrderTranscription problem(fixed_order_setup(instance, order, options));
  if (start != nullptr && static_cast<int>(start->x.size()) != problem.num_variables())
    throw std::invalid_argument("solve_fixed_order: the start point has " + std::to_string(start->x.size()) +
                                " variables, the transcription " + std::to_string(problem.num_variables()));

  const NlpSummary summary = solve_nlp(problem, options.nlp, start);
  if (solution != nullptr) *solution = summary.solution;

  Result r;
  r.instance = instance;
  r.method = "fixed-order";
  r.status = summary.status;
  r.order = order;
  r.nlp_solves = 1;
  r.solver = {{"name", "ipopt"},
              {"ipopt_status", summary.ipopt_status},
              {"iterations", summary.iterations},
              {"objective", summary.objective},
              {"constraint_violation", summary.constraint_violation},
              {"variables", problem.num_variables()},
              {"constraints", problem.num_constraints()},
              {"solve_time_s", summary.wall_time_s},
              {"options", options.to_json()}};
  if (has_solution(summary.status)) {
    const double* x = summary.solution.x.data();
    r.energy = summary.objective;
    r.passage_times = problem.passage_times(x);
    r.trajectory = problem.sample(x, options.samples);
  } else {
    // No trajectory and no energy for an unsolved order: a number here would be read
    // as an answer.
    r.energy = std::numeric_limits<double>::quiet_NaN();
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return r;
}

}  // namespace multigoal
