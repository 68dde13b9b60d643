#pragma once
// The fixed-order trajectory optimiser: given an instance and a visit order, the
// energy-optimal motion through the waypoints in that order, with free passage times.

#include <vector>

#include <nlohmann/json.hpp>

#include "instance.hpp"
#include "nlp_solve.hpp"
#include "result.hpp"
#include "transcription.hpp"

namespace multigoal {

struct FixedOrderOptions {
  int segments = 3;                 // S, collocation segments per phase (README: convergence study)
  double min_phase_duration = 0.02; // [s], lower bound on the time between two visits
  // 4001 rather than the contract's minimum of 2001: verify replays torques linearly
  // interpolated between samples, and on fast motions (random orders on LAT-18) 2001
  // samples alone made the replay miss by 1.3 mm.
  int samples = 4001;               // trajectory samples written to the result
  NlpOptions nlp;                   // tolerance, iteration and wall-clock limits

  // Throws InputError naming the option when a value is out of range for `instance`.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};

// Seconds on the monotonic clock, which every process of the machine shares: a deadline
// computed in a parent means the same instant in its worker processes.
double monotonic_seconds();
// Shortens options.nlp.time_limit_s to what is left until `deadline` (monotonic_seconds;
// 0 = none). Returns false, leaving the options alone, when the deadline has passed.
bool limit_to_deadline(FixedOrderOptions& options, double deadline);

// Solves the order (waypoint ids) and fills a Result with method "fixed-order". Throws
// InputError on a bad order or options; a solver failure is a status, not an exception.
Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options);

// The same solve from `start` instead of the spline guess (its duals too when
// options.nlp.warm_start is set; start = nullptr: the spline guess). When `solution` is
// given it receives Ipopt's last primal-dual point, also when the solve did not converge.
Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const NlpPoint* start, NlpPoint* solution);

// The transcription setup solve_fixed_order uses for `order` (no checks).
TranscriptionSetup fixed_order_setup(const Instance& instance, const std::vector<int>& order,
                                     const FixedOrderOptions& options);

}  // namespace multigoal
