#pragma once
// The one place that talks to Ipopt (3.11, MUMPS). Options are validated before any
// work starts; the summary says what was asked and what ran.

#include <atomic>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "base/run_control.hpp"
#include "base/status.hpp"
#include "nlp/nlp_problem.hpp"

namespace multigoal {

struct NlpOptions {
  double tolerance = 1e-8;             // Ipopt tol
  double acceptable_tolerance = 1e-6;  // Ipopt acceptable_tol
  int max_iterations = 3000;
  double time_limit_s = 0.0;           // wall clock; 0 = none. Checked every iteration.
  bool exact_hessian = true;           // false: Ipopt's limited-memory quasi-Newton
  int print_level = 0;                 // Ipopt print_level, 0..12
  // Warm start: when `warm_start` is set, Ipopt starts from these primal and dual values.
  bool warm_start = false;
  // The starting point is near a solution (the surrogate's durations, a coarser mesh's
  // solution, a neighbouring order's): the barrier starts as small as for a warm start.
  bool close_start = false;

  // Throws InputError naming the option when a value is out of its range.
  void validate() const;
  nlohmann::json to_json() const;
};
// The options above but warm_start and close_start (set by the callers that know their
// starting point).
const OptionTable<NlpOptions>& nlp_option_table();

// Primal and dual point of a solve, enough to warm-start a related one.
struct NlpPoint {
  std::vector<double> x, z_lower, z_upper, multipliers;
};

struct NlpSummary {
  Status status = Status::NotRun;
  std::string ipopt_status;       // Ipopt's own name for how it ended
  int iterations = 0;
  // Iterations whose step needed a Hessian perturbation for the right inertia (Ipopt's
  // lg(rg) column): a measure of how far from convex the problem looked along the way.
  int inertia_corrections = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;  // max |g - bound| at the returned point
  double wall_time_s = 0.0;
  NlpPoint solution;              // the last iterate (valid also when not converged)
};

// One Ipopt option: a string, a number or an integer value.
struct IpoptOption {
  std::string name;
  std::variant<std::string, double, int> value;
};
// The Ipopt options of our solves for `options` (with the warm-start ones when
// options.warm_start): the one list solve_nlp and Bonmin's Ipopt both set. The time limit
// is not among them (solve_nlp checks it every iteration itself).
std::vector<IpoptOption> ipopt_options(const NlpOptions& options);

// Solves `problem`. `start` overrides problem.initial_point() (and, with
// options.warm_start, supplies the dual values). Never throws on solver failure: the
// status says what happened; a stop requested on `stop` ends the solve within an
// iteration with Status::Interrupted.
NlpSummary solve_nlp(const NlpProblem& problem, const NlpOptions& options, const NlpPoint* start = nullptr,
                     const StopToken& stop = StopToken::signals());

}  // namespace multigoal
