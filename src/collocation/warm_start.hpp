#pragma once
// Initial points for a neighbouring visit order, built from the solution of the current
// one (the local search of heuristic/local_search.hpp solves hundreds of orders that
// differ from the current order in a few phases).
//
// The route is start -> visits -> goal; phase k runs from route stop k to stop k + 1.
// A phase of the new route between the same two stops as a phase of the old route is
// taken from it:
// - in the same direction: durations, node states and controls copied;
// - in the opposite direction (inside a reversed run): the same path traversed
//   backwards, q the same, qd negated, qdd the same, nodes and control points in reverse
//   order. The scheme is symmetric in time, so such a phase satisfies its defects and
//   has the same energy as the old one.
// The other ("fresh") phases share the time the old route's unused phases had: each gets
// min_phase_duration plus an equal part of the rest, so the durations keep their bounds
// and their sum. Inside a fresh phase the guess is the
// cubic Hermite curve between its end states; the velocity at a stop that only fresh
// phases touch is the central difference of its neighbours' joint angles.

#include <vector>

#include "collocation/transcription.hpp"
#include "nlp/nlp_solve.hpp"

namespace multigoal {

struct PhaseSource {
  enum class Kind { Copied, Reversed, Fresh };
  Kind kind = Kind::Fresh;
  int old_phase = -1;  // for Copied and Reversed
};

// Where each phase of new_order's route comes from in old_order's route (both are
// permutations of the same waypoint ids; throws std::invalid_argument otherwise).
std::vector<PhaseSource> phase_sources(const std::vector<int>& old_order, const std::vector<int>& new_order);

// The primal guess for new_order from old_x, a point of old_order's transcription.
// `layout` is a transcription of the same instance, segment count and number of visits
// (either order's: only its index functions, t_final and min_phase_duration are read).
std::vector<double> warm_start_guess(const FixedOrderTranscription& layout, const std::vector<int>& old_order,
                                     const std::vector<double>& old_x, const std::vector<int>& new_order);

// The guess above with duals: constraint multipliers and bound multipliers of copied and
// reversed phases mapped from old (for a reversed phase the defect rows of mirrored
// segments swap; position rows change sign, velocity rows do not), the waypoint and
// duration-sum rows copied, and zero multipliers for fresh phases.
NlpPoint warm_start_point(const FixedOrderTranscription& layout, const std::vector<int>& old_order,
                          const NlpPoint& old, const std::vector<int>& new_order);

}  // namespace multigoal
