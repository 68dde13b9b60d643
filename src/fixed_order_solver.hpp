#pragma once
// The fixed-order trajectory optimiser: given an instance and a visit order, the
// energy-optimal motion through the waypoints in that order, with free passage times.

#include <vector>

#include <nlohmann/json.hpp>

#include "instance.hpp"
#include "nlp_solve.hpp"
#include "result.hpp"

namespace multigoal {

struct FixedOrderOptions {
  int segments = 4;                 // S, collocation segments per phase (README: convergence study)
  double min_phase_duration = 0.02; // [s], lower bound on the time between two visits
  int samples = 2001;               // trajectory samples written to the result
  NlpOptions nlp;                   // tolerance, iteration and wall-clock limits

  // Throws InputError naming the option when a value is out of range for `instance`.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};

// Solves the order (waypoint ids) and fills a Result with method "fixed-order". Throws
// InputError on a bad order or options; a solver failure is a status, not an exception.
Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options);

}  // namespace multigoal
