#pragma once
// A cheap energy estimate for a visit order, to rank orders before any full NLP solve.
// The motion is restricted to one family: in joint space, the
// clamped cubic spline (at rest at both ends) through the inverse-kinematics points of
// start, visits and goal on the instance's elbow branch; only the phase durations are
// free, and NLopt's L-BFGS chooses them (sum = t_final, each > min_phase_duration, kept
// by a softmax parametrisation).
// The energy is the NLP's own integral of tau1^2 + tau2^2, with tau from the arm's
// inverse dynamics along the spline, by Gauss-Legendre quadrature per phase. Every
// such curve is a feasible motion, so the estimate lies above the NLP optimum of the
// same order on the same branch (up to quadrature error), not below.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "base/status.hpp"
#include "model/instance.hpp"
#include "model/robot_model.hpp"

namespace multigoal {

struct SurrogateOptions {
  double min_phase_duration = 0.02;  // [s], as FixedOrderOptions: the NLP's lower bound
  int quadrature_points = 5;         // Gauss-Legendre points per phase (5: exact to degree 9)
  int max_evaluations = 1000;        // energy evaluations NLopt may spend
  double relative_tolerance = 1e-10; // NLopt ftol_rel on the energy
  double time_limit_s = 0.0;         // NLopt maxtime; 0 = none

  void validate() const;  // throws InputError naming the option
  // Also checks min_phase_duration against the instance's t_final and phase count.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};
const OptionTable<SurrogateOptions>& surrogate_option_table();

struct SurrogateEstimate {
  // Optimal: NLopt converged (ftol/xtol); Acceptable: it stopped at its roundoff limit
  // (the point is kept); IterationLimit, TimeLimit: out of evaluations or time;
  // NumericalFailure: NLopt failed or the energy was not finite.
  Status status = Status::NotRun;
  // Energy of the returned durations, never above that of the starting durations
  // (uniform unless given). Whatever the status, it is the energy of a feasible motion
  // through the points; NaN only when no finite energy was found.
  double energy = 0.0;
  std::vector<double> passage_times;  // one per waypoint, in visit order [s]
  int evaluations = 0;                // energy evaluations, including the first and last
  double wall_time_s = 0.0;
  // Added fields:
  std::vector<double> durations;      // the N + 1 phase durations [s]
  double uniform_energy = 0.0;        // energy with all durations t_final / (N + 1)
  std::string nlopt_result;           // NLopt's own name for how it ended
};

// Throws InputError on a bad order or bad options; a failure of NLopt is a status.
// `initial_durations` (one per phase, positive, rescaled to sum to t_final; empty: all
// t_final / (N + 1)) is where L-BFGS starts, e.g. the durations a neighbour inherits
// from the order it neighbours (inherited_durations).
SurrogateEstimate estimate_energy(const Instance& instance, const std::vector<int>& order,
                                  const SurrogateOptions& options, const std::vector<double>& initial_durations = {});

// The joint points of the curve: start, each visit in order, goal, by inverse
// kinematics on the instance's elbow branch, q1 unwrapped so that each hop turns joint 1
// by at most pi.
std::vector<Vec2> surrogate_joint_points(const Instance& instance, const std::vector<int>& order);

// Durations for `child` from those of `parent` (same waypoints, parent_durations one per
// phase): a phase between the same two stops as one of the parent's keeps its duration;
// the new phases share what the parent's vanished ones had, by the square root of their
// joint-space length. The sum is the parent's. The start of a neighbour's estimate.
std::vector<double> inherited_durations(const Instance& instance, const std::vector<int>& parent,
                                        const std::vector<double>& parent_durations,
                                        const std::vector<int>& child);
// The same with the child's joint points (surrogate_joint_points(instance, child)) given,
// for a caller that needs them anyway.
std::vector<double> inherited_durations(const std::vector<Vec2>& child_joint_points, const std::vector<int>& parent,
                                        const std::vector<double>& parent_durations,
                                        const std::vector<int>& child);

// The joint velocities a clamped spline has at its first and last points: at rest for
// a whole motion; a piece of a longer curve (windowed_surrogate.hpp) takes the longer
// curve's there.
struct SplineEnds {
  Vec2 first_velocity{0.0, 0.0}, last_velocity{0.0, 0.0};
};

// The inner function: energy of the clamped cubic spline through `joint_points` (n >= 2)
// with phase durations `durations` (n - 1, each > 0), and when `gradient` is given its
// exact derivative with respect to the durations (adjoint of the spline's tridiagonal
// system). `quadrature_points` >= 1 Gauss-Legendre points per phase. Given
// `phase_energies`, each phase's share of the energy; given `knot_velocities`, the
// spline's joint velocity at each point.
double surrogate_curve_energy(const RobotModel& robot, const std::vector<Vec2>& joint_points,
                              const std::vector<double>& durations, int quadrature_points,
                              std::vector<double>* gradient = nullptr, const SplineEnds& ends = {},
                              std::vector<double>* phase_energies = nullptr,
                              std::vector<Vec2>* knot_velocities = nullptr);

// How well a predicted score ranks items the way the actual score does (lower = better
// in both). Ties count half in the pair share; Spearman uses average ranks; Kendall is tau-b.
struct RankAgreement {
  int items = 0;
  double spearman = 0.0;
  double kendall_tau = 0.0;
  double pairs_ordered_correctly = 0.0;  // share of pairs with distinct actual scores
  // Whether the item with the lowest actual score is among the k lowest predicted, for
  // each k in `top_k_sizes`.
  std::vector<int> top_k_sizes;
  std::vector<bool> best_in_top_k;
};

// Throws std::invalid_argument unless both have the same size >= 2.
RankAgreement rank_agreement(const std::vector<double>& predicted, const std::vector<double>& actual,
                             const std::vector<int>& top_k_sizes = {1, 5, 10});

}  // namespace multigoal
