#include "solve/fixed_order_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "base/number_format.hpp"
#include "collocation/mesh_refinement.hpp"
#include "collocation/transcription.hpp"
#include "solve/energy_surrogate.hpp"

namespace multigoal {

const OptionTable<MeshOptions>& mesh_option_table() {
  using namespace option_range;
  static const OptionTable<MeshOptions> table = OptionTable<MeshOptions>()
      .flag("refine", "!--uniform-mesh", &MeshOptions::refine,
            "No mesh refinement: one solve on --segments per phase (results say status optimal only as Ipopt's "
            "word, with no accuracy check)")
      .number("tolerance", "--mesh-tol", &MeshOptions::tolerance, closed(1e-10, 0.1),
              "Mesh refinement tolerance, relative: drift per phase / arm reach, energy gap / energy")
      .number("max_passes", "--mesh-max-passes", &MeshOptions::max_passes, closed(1, 20),
              "Solves per order, the first included")
      .number("max_segments", "--mesh-max-segments", &MeshOptions::max_segments, closed(1, 256),
              "Most segments per phase refinement may use")
      .number("limit_tolerance", "--mesh-limit-tol", &MeshOptions::limit_tolerance, closed(1e-8, 0.1),
              "Largest excess over a joint limit between collocation points, relative to the limit");
  return table;
}

void MeshOptions::validate() const { mesh_option_table().validate(*this); }
nlohmann::json MeshOptions::to_json() const { return mesh_option_table().to_json(*this); }

const char* to_string(DurationGuess guess) {
  return guess == DurationGuess::Surrogate ? "surrogate" : "spline";
}

const char* to_string(BranchGuess guess) {
  switch (guess) {
    case BranchGuess::Instance: return "instance";
    case BranchGuess::Nearest: return "nearest";
    case BranchGuess::Best: return "best";
  }
  return "?";
}

const OptionTable<FixedOrderOptions>& fixed_order_option_table() {
  using namespace option_range;
  using G = DurationGuess;
  static const OptionTable<FixedOrderOptions> table = OptionTable<FixedOrderOptions>()
      .number("segments", "--segments", &FixedOrderOptions::segments, closed(1, 64),
              "Collocation segments per phase (of the first pass)")
      .choice("guess", "--guess", &FixedOrderOptions::guess,
              {{to_string(G::Surrogate), G::Surrogate}, {to_string(G::Spline), G::Spline}},
              "Phase durations of the initial guess: the energy surrogate's (default) or a minimum-jerk profile")
      .choice("branches", "--branches", &FixedOrderOptions::branches,
              {{to_string(BranchGuess::Instance), BranchGuess::Instance},
               {to_string(BranchGuess::Nearest), BranchGuess::Nearest},
               {to_string(BranchGuess::Best), BranchGuess::Best}},
              "Elbow branch of the guess at each visit: the instance's, the nearest configuration, or (with position "
              "limits) the better of the two solves")
      .number("min_phase_duration", "--min-phase", &FixedOrderOptions::min_phase_duration, above(0),
              "Shortest time between two visits [s], below t_final / phases")
      .number("samples", "--samples", &FixedOrderOptions::samples, closed(2, 1000000),
              "Trajectory samples in the result", "from the mesh")
      .nested(&FixedOrderOptions::mesh, mesh_option_table(), "mesh")
      .nested(&FixedOrderOptions::nlp, nlp_option_table(), "");
  return table;
}

void FixedOrderOptions::validate(const Instance& instance) const {
  fixed_order_option_table().validate(*this);
  nlp.validate();
  check_min_phase_duration(instance, min_phase_duration);
}

nlohmann::json FixedOrderOptions::to_json() const { return fixed_order_option_table().to_json(*this); }

bool limit_to_deadline(FixedOrderOptions& options, double deadline) {
  if (deadline <= 0) return true;
  const double left = deadline - monotonic_seconds();
  if (left <= 0) return false;
  options.nlp.time_limit_s = options.nlp.time_limit_s > 0 ? std::min(options.nlp.time_limit_s, left) : left;
  return true;
}

TranscriptionSetup fixed_order_setup(const Instance& instance, const std::vector<int>& order,
                                     const FixedOrderOptions& options) {
  TranscriptionSetup setup;
  setup.robot = instance.robot;
  setup.start_q = start_configuration(instance);
  setup.elbow = instance.elbow;
  for (int id : order) setup.visit_points.push_back(instance.waypoints[instance.index_of(id)].p);
  setup.goal = instance.goal;
  setup.t_final = instance.t_final;
  setup.segments = options.segments;
  setup.min_phase_duration = options.min_phase_duration;
  if (options.branches == BranchGuess::Nearest) {
    // At each visit the configuration nearest the previous one, whichever its branch.
    const RobotModel robot(instance.robot);
    Vec2 previous = setup.start_q;
    for (const Vec2& p : setup.visit_points) {
      const auto down = robot.next_configuration(p, Elbow::Down, previous);
      const auto up = robot.next_configuration(p, Elbow::Up, previous);
      auto distance = [&](const std::optional<Vec2>& q) {
        return q ? std::abs((*q)[0] - previous[0]) + std::abs((*q)[1] - previous[1]) : kNoLimit;
      };
      const bool take_up = distance(up) < distance(down);
      setup.visit_elbows.push_back(take_up ? Elbow::Up : Elbow::Down);
      if (take_up ? up : down) previous = take_up ? *up : *down;
    }
  }
  return setup;
}

Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const StopToken& stop) {
  return solve_fixed_order(instance, order, options, nullptr, nullptr, nullptr, stop);
}

void sample_solution(const Instance& instance, const FixedOrderOptions& options, const std::vector<double>& final_x,
                     Result& r) {
  TranscriptionSetup setup = fixed_order_setup(instance, r.order, options);
  if (r.solver.mesh && !r.solver.mesh->segments.empty()) setup.phase_segments = r.solver.mesh->segments;
  const FixedOrderTranscription problem(setup);
  if (static_cast<int>(final_x.size()) != problem.num_variables())
    throw std::invalid_argument("sample_solution: the point does not fit the result's mesh");
  const double* x = final_x.data();
  r.trajectory = problem.sample(x, options.samples > 0 ? options.samples : automatic_sample_count(problem, x));
  r.passage_times = problem.passage_times(x);
  r.visit_elbows = problem.visit_elbows(x);
}

int automatic_sample_count(const FixedOrderTranscription& problem, const double* x) {
  double shortest = problem.setup().t_final;
  for (int p = 0; p < problem.num_phases(); ++p)
    shortest = std::min(shortest, x[problem.duration_index(p)] / problem.segments_in(p));
  const double wanted = 16.0 * problem.setup().t_final / std::max(shortest, 1e-9) + 1.0;
  return static_cast<int>(std::clamp(wanted, 4001.0, 200001.0));
}

namespace {

// An estimate this far over tolerance (for the default 1e-5: a drift of 2 cm, or an energy
// gap of 1% of a phase's share) marks a coarse solution that is no start for a finer mesh.
constexpr double kColdRestartRatio = 1000.0;

}  // namespace

Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const NlpPoint* start, NlpPoint* solution, std::vector<double>* final_x,
                         const StopToken& stop) {
  if (options.branches == BranchGuess::Best && start == nullptr && instance.robot.limits.has_position()) {
    // Position limits make the branch at each visit a choice the NLP rarely changes on its
    // own: solve from both guesses and keep the better.
    FixedOrderOptions each = options;
    each.branches = BranchGuess::Instance;
    NlpPoint first_solution;
    std::vector<double> first_x;
    Result a = solve_fixed_order(instance, order, each, nullptr, &first_solution, &first_x, stop);
    each.branches = BranchGuess::Nearest;
    NlpPoint second_solution;
    std::vector<double> second_x;
    Result b = solve_fixed_order(instance, order, each, nullptr, &second_solution, &second_x, stop);
    const bool second = has_solution(b.status) && (!has_solution(a.status) || ranks_before(b.status, b.energy, a.status, a.energy));
    Result& kept = second ? b : a;
    if (solution != nullptr) *solution = second ? second_solution : first_solution;
    if (final_x != nullptr) *final_x = second ? second_x : first_x;
    kept.nlp_solves = a.nlp_solves + b.nlp_solves;
    kept.wall_time_s = a.wall_time_s + b.wall_time_s;
    kept.solver.branches = BranchChoice{second, a.status, b.status, a.energy, b.energy};
    kept.solver.options = options.to_json();
    return kept;
  }
  const auto began = std::chrono::steady_clock::now();
  check_visit_order(instance, order);
  options.validate(instance);
  TranscriptionSetup setup = fixed_order_setup(instance, order, options);
  if (start == nullptr && options.guess == DurationGuess::Surrogate) {
    SurrogateOptions surrogate;
    surrogate.min_phase_duration = options.min_phase_duration;
    // The transcription falls back to its own durations when these are unusable (NaN
    // after a surrogate failure).
    setup.initial_durations = estimate_energy(instance, order, surrogate).durations;
  }
  auto problem = std::make_unique<FixedOrderTranscription>(setup);
  if (start != nullptr && static_cast<int>(start->x.size()) != problem->num_variables())
    throw std::invalid_argument("solve_fixed_order: the start point has " + std::to_string(start->x.size()) +
                                " variables, the transcription " + std::to_string(problem->num_variables()));
  // One wall-clock budget for all passes.
  const double deadline = options.nlp.time_limit_s > 0 ? monotonic_seconds() + options.nlp.time_limit_s : 0.0;

  // The transcription's own start is near the optimum when it has the surrogate's durations.
  const bool surrogate_start = !setup.initial_durations.empty() &&
                               std::all_of(setup.initial_durations.begin(), setup.initial_durations.end(),
                                           [](double h) { return std::isfinite(h); });
  NlpOptions first_pass = options.nlp;
  first_pass.close_start = start != nullptr || surrogate_start;
  NlpSummary summary = solve_nlp(*problem, first_pass, start, stop);
  if (solution != nullptr) *solution = summary.solution;
  int solves = 1, iterations = summary.iterations, corrections = summary.inertia_corrections, cold_restarts = 0;
  double solve_time = summary.wall_time_s;

  // Refinement passes: each records the mesh it solved on and that solution's estimate.
  MeshRecord mesh;
  mesh.outcome = options.mesh.refine ? MeshOutcome::NotSolved : MeshOutcome::Off;
  mesh.tolerance = options.mesh.tolerance;
  double worst_ratio = std::numeric_limits<double>::quiet_NaN();
  const double reach = instance.robot.l1 + instance.robot.l2;
  while (options.mesh.refine && has_solution(summary.status)) {
    const double* x = summary.solution.x.data();
    const auto errors = estimate_phase_errors(*problem, x);
    const auto ratios = tolerance_ratios(errors, options.mesh.tolerance, reach, options.mesh.limit_tolerance);
    double max_drift = 0.0, gap = 0.0, energy = 0.0, violation = 0.0;
    for (const auto& e : errors) {
      max_drift = std::max(max_drift, e.drift_m);
      violation = std::max(violation, e.limit_violation);
      gap += e.energy_gap;
      energy += e.energy;
    }
    worst_ratio = *std::max_element(ratios.begin(), ratios.end(), [](double a, double b) { return !(a >= b); });
    const std::vector<int> segments = problem->setup().phase_segments;  // the mesh x lives on
    mesh.passes.push_back(MeshPass{segments, summary.objective, summary.iterations, max_drift,
                                   energy > 0 ? gap / energy : gap, worst_ratio, violation,
                                   static_cast<int>(std::count_if(ratios.begin(), ratios.end(),
                                                                  [](double r) { return !(r <= 1.0); }))});
    if (worst_ratio <= 1.0) {
      mesh.outcome = MeshOutcome::Met;
      break;
    }
    const int max_segments = std::max(options.mesh.max_segments, options.segments);
    std::vector<int> next = refined_segment_counts(segments, ratios, max_segments);
    if (violation > 0.0) {
      // A limit crossed between the checks falls more slowly with the segment length.
      std::vector<double> limit_ratios;
      for (const auto& e : errors) limit_ratios.push_back(e.limit_violation / options.mesh.limit_tolerance);
      const std::vector<int> for_limits = refined_segment_counts(segments, limit_ratios, max_segments, 2.0);
      for (std::size_t p = 0; p < next.size(); ++p) next[p] = std::max(next[p], for_limits[p]);
    }
    if (next == segments) {
      mesh.outcome = MeshOutcome::SegmentCap;
      break;
    }
    if (solves >= options.mesh.max_passes) {
      mesh.outcome = MeshOutcome::PassCap;
      break;
    }
    FixedOrderOptions pass_options = options;
    if (!limit_to_deadline(pass_options, deadline)) {
      mesh.outcome = MeshOutcome::TimeLimit;
      break;
    }
    if (stop.stop_requested()) {
      mesh.outcome = MeshOutcome::Interrupted;
      break;
    }
    setup.phase_segments = next;
    auto refined = std::make_unique<FixedOrderTranscription>(setup);
    NlpPoint guess;
    guess.x = transfer_solution(*problem, x, *refined);
    pass_options.nlp.warm_start = false;  // the primal point only: the duals do not carry over
    pass_options.nlp.close_start = true;
    NlpSummary next_summary = solve_nlp(*refined, pass_options.nlp, &guess, stop);
    ++solves;
    iterations += next_summary.iterations;
    corrections += next_summary.inertia_corrections;
    solve_time += next_summary.wall_time_s;
    if (worst_ratio > kColdRestartRatio && solves < options.mesh.max_passes && limit_to_deadline(pass_options, deadline)) {
      // So far over tolerance, the coarse solution is no motion of the arm: it exploits the
      // gaps between collocation points (a joint spinning where the cost does not look), and
      // a fine mesh started from it stays in that basin. A cold start on the refined mesh
      // does not (docs/numerics.md, Mesh refinement); the better of the two goes on.
      pass_options.nlp.close_start = surrogate_start;
      NlpSummary cold = solve_nlp(*refined, pass_options.nlp, nullptr, stop);
      ++solves;
      iterations += cold.iterations;
      corrections += cold.inertia_corrections;
      solve_time += cold.wall_time_s;
      ++cold_restarts;
      if (has_solution(cold.status) && (!has_solution(next_summary.status) || cold.objective < next_summary.objective))
        next_summary = std::move(cold);
    }
    if (!has_solution(next_summary.status)) {
      // Keep the last converged pass; its estimate is over tolerance.
      mesh.outcome = MeshOutcome::RefinedSolveFailed;
      mesh.refined_status = next_summary.status;
      break;
    }
    problem = std::move(refined);
    summary = std::move(next_summary);
  }
  Status status = summary.status;
  if (options.mesh.refine && has_solution(status) && mesh.outcome != MeshOutcome::Met) status = Status::Inaccurate;

  Result r;
  r.instance = instance;
  r.method = "fixed-order";
  r.status = status;
  r.order = order;
  r.nlp_solves = solves;
  r.solver.name = "ipopt";
  r.solver.ipopt_status = summary.ipopt_status;
  r.solver.iterations = iterations;
  r.solver.inertia_corrections = corrections;
  r.solver.initial_guess = start != nullptr ? "given" : to_string(options.guess);
  r.solver.objective = summary.objective;
  r.solver.constraint_violation = summary.constraint_violation;
  r.solver.variables = problem->num_variables();
  r.solver.constraints = problem->num_constraints();
  r.solver.solve_time_s = solve_time;
  r.solver.options = options.to_json();
  mesh.worst_ratio = worst_ratio;
  // The mesh of the returned solution (not of a refined solve that failed).
  mesh.segments = problem->setup().phase_segments;
  mesh.cold_restarts = cold_restarts;
  r.solver.mesh = std::move(mesh);
  if (has_solution(summary.status)) {
    const double* x = summary.solution.x.data();
    if (final_x != nullptr) *final_x = summary.solution.x;
    r.energy = summary.objective;
    r.passage_times = problem->passage_times(x);
    r.visit_elbows = problem->visit_elbows(x);
    r.trajectory =
        problem->sample(x, options.samples > 0 ? options.samples : automatic_sample_count(*problem, x));
  } else {
    // No trajectory and no energy for an unsolved order: a number here would be read
    // as an answer.
    r.energy = std::numeric_limits<double>::quiet_NaN();
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return r;
}

}  // namespace multigoal
