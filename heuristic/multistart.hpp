#pragma once
// The paper's biased-randomised multi-start (its section 3.1): candidate orders from
// the geometry (candidate_orders.hpp), then the fixed-order optimiser on the best K of
// them by turning angle, in worker processes; the lowest energy wins.

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "heuristic/candidate_orders.hpp"
#include "heuristic/multistart_report.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

struct MultistartOptions {
  CandidateOptions candidates;
  int nlp_top = 30;          // K: candidates solved, best turning angle first
  int jobs = 0;              // worker processes; 0 = number of cores
  double time_limit_s = 0.0; // whole run, wall clock; 0 = none
  // Per candidate (its own nlp.time_limit_s is a cap per solve). Its guess, the
  // surrogate's durations by default, is beyond the paper, which does not say how its
  // NLPs start; on the paper instances both guesses give every candidate the same energy.
  FixedOrderOptions solve;

  void validate(const Instance& instance) const;  // throws InputError naming the option
  nlohmann::json to_json() const;                 // jobs as resolved (resolve_jobs)
};
// The candidates' options beside its own; the solve's under "solve" (its per-solve time
// limit is not on the command line: --time-limit is the whole run's).
const OptionTable<MultistartOptions>& multistart_option_table();

// Progress lines for a person watching (stderr in the command line).
using ProgressSink = std::function<void(const std::string&)>;

// Result with method "multistart" and a MultistartReport (every evaluated order: rank,
// turning angle, status, energy, solve time; the candidate list's summary; the options).
// Status: the best candidate's, or when none solved, the first-ranked candidate's failure.
// A stop requested on `stop` hands out no more candidates (search_outcome interrupted).
Result run_multistart(const Instance& instance, const MultistartOptions& options, const ProgressSink& progress = {},
                      const StopToken& stop = StopToken::signals());

}  // namespace multigoal
