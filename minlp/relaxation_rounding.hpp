#pragma once
// From a node of the assignment relaxation to full visit orders (waypoint indices) that
// keep the node's fixed visits: the relaxation's trajectory guess and the roundings of
// its solution that the relaxation bound tries as incumbents.

#include <vector>

#include "minlp/assignment_relaxation.hpp"
#include "minlp/assignment_state.hpp"

namespace multigoal {

// The waypoint indices of a state's visits: assigned ones as fixed, the others filled
// with the unused waypoints in ascending order (the relaxation's trajectory guess).
std::vector<int> completed_order(const AssignmentState& state);

// Greedy: each open visit takes the free waypoint with the largest b.
std::vector<int> greedy_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                 const std::vector<double>& x);
// Proximity: the free waypoints in the order in which the relaxation's motion passes
// closest to them; the relaxation's b may be spread thin while its motion already sweeps
// past the waypoints in a sensible order.
std::vector<int> proximity_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                    const std::vector<double>& x);

}  // namespace multigoal
