#pragma once
// Mesh refinement of the fixed-order transcription (docs/numerics.md, Mesh refinement): an error
// estimate per phase of a solution, the segment counts that should meet a tolerance, and
// the transfer of a solution onto a refined mesh as the next solve's starting point.
//
// The estimate has two parts, both computed from the collocation interpolant alone:
// - drift: the transcription makes q' = qd hold only at the five points of a segment;
//   between them the position interpolant's rate differs from the velocity interpolant.
//   The integral of that difference over a phase (largest joint, times the arm's reach
//   l1 + l2) bounds how far a replay of the phase's torques drifts from the interpolant in
//   the workspace, before any growth by the dynamics. (The velocity equation qd' = qdd
//   holds exactly between the points, by the choice of qdd as the control.)
// - energy gap: the cost sees the torque only at the five Lobatto points of a segment.
//   The torque of the interpolant between them can differ, most on fast motions where
//   the Coriolis terms are large; the gap is |energy by an 8-point Gauss-Legendre rule per
//   segment - energy by the Lobatto rule| for the phase.
// Both fall as the segments shrink, at about the fifth power of the segment length (the
// degree of the interpolant; tests/test_mesh_refinement.cpp measures it).
// - limit violation: the NLP holds the joint limits at the five points of a segment only;
//   between them the interpolant's torque, speed or angle can cross a limit. The largest
//   excess over the phase, relative to the limit (for an angle: to the width of its range),
//   read at the same sixteen points per segment.

#include <vector>

#include <nlohmann/json.hpp>

#include "collocation/transcription.hpp"

namespace multigoal {

struct PhaseErrorEstimate {
  double drift_m = 0.0;     // workspace drift bound of the phase [m]
  double energy_gap = 0.0;  // |Gauss-Legendre - Lobatto| energy of the phase [N^2 m^2 s]
  double energy = 0.0;      // the phase's energy by the fine rule
  double limit_violation = 0.0;  // largest relative excess over a joint limit (0: within)
};

std::vector<PhaseErrorEstimate> estimate_phase_errors(const FixedOrderTranscription& transcription, const double* x);

// How far a solution's estimate is from a relative tolerance, as one number per phase:
// the larger of drift / (tol * reach) and energy_gap / (tol * total energy / phases). A
// phase meets the tolerance when its ratio is at most 1; then the largest drift is at most
// tol * reach and the energy gaps add up to at most tol * total energy.
// With joint limits, limit_violation / limit_tolerance counts too.
std::vector<double> tolerance_ratios(const std::vector<PhaseErrorEstimate>& errors, double tolerance,
                                     double reach, double limit_tolerance = 1.0);

// The largest relative excess of an interpolant point over the robot's limits: torque
// and speed relative to the limit, an angle relative to its range's width (to 1 rad
// when the range is open on one side). 0 within every limit.
double relative_limit_violation(const JointLimits& limits, const Vec2& q, const Vec2& qd, const Vec2& tau);

// Segment counts for the next pass: a phase over tolerance gets the count that the fifth-
// order fall predicts would meet it (with a safety factor), at least one more segment and
// at most four times as many and max_segments; the other phases keep theirs.
// `order` is the power of the segment length at which the ratio is expected to fall: 5
// for drift and energy gap; about 2 for a limit violation, which is largest where a
// torque leaves its bound with a kink that the polynomials round off.
std::vector<int> refined_segment_counts(const std::vector<int>& segments, const std::vector<double>& ratios,
                                        int max_segments, double order = 5.0);

// The primal point of `to` (same instance and visits, other segment counts) that samples
// the collocation interpolant of solution x of `from`: same durations, node states and
// controls read off the interpolant at their times.
std::vector<double> transfer_solution(const FixedOrderTranscription& from, const double* x,
                                      const FixedOrderTranscription& to);

}  // namespace multigoal
