#pragma once
// The continuous relaxation of the MINLP of docs/formulation.md, section 4, for the
// branch-and-bound: the fixed-order GL5 transcription with the visit order replaced by
// assignment variables b_kj (the k-th visit is waypoint j), 0 <= b_kj <= 1.
//
//   variables   : the transcription's (same indices), then b_kj, N*N, row-major by visit
//   constraints : the transcription's rows (same indices), except that the waypoint rows
//                 of visit k read FK(q(t_k)) - sum_j b_kj p_j = 0; then N rows
//                 sum_j b_kj = 1 (one per visit k), then N rows sum_k b_kj = 1 (one per
//                 waypoint j)
//   objective   : the transcription's energy (b does not enter it)
//
// One collocation code: the class holds a FixedOrderTranscription built for a
// placeholder order (the instance's waypoints in ascending id order) and delegates every
// evaluation to it, then replaces the placeholder targets in the waypoint rows by
// sum_j b_kj p_j and appends the assignment rows. b enters linearly, so the Hessian is
// the transcription's.
//
// Waypoint j is the j-th waypoint in ascending id order (waypoint_id(j) gives its id);
// orders everywhere in this API are lists of waypoint ids, as in the rest of multigoal.
//
// The relaxation is non-convex: a local solve of it is not a valid lower bound in
// general (docs/formulation.md, section 4); report its value as a relaxation value, never as
// a certificate.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "base/option_table.hpp"
#include "collocation/transcription.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_problem.hpp"

namespace multigoal {

struct RelaxationSetup {
  int segments = 3;                  // S, as FixedOrderOptions::segments
  double min_phase_duration = 0.02;  // as FixedOrderOptions::min_phase_duration
};
// The same two options (keys, flags, ranges) as FixedOrderOptions'.
const OptionTable<RelaxationSetup>& relaxation_setup_option_table();

// b_{visit, waypoint} fixed to value (0 or 1) by a branch-and-bound node.
struct AssignmentFixing {
  int visit;     // k, 0..N-1
  int waypoint;  // j, 0..N-1 (index in ascending id order, not the id)
  double value;  // 0 or 1
};

// How initial_point_for_order sets b.
enum class AssignmentStart {
  Permutation,  // b at the permutation of the order
  Uniform,      // b_kj = 1/N everywhere (the trajectory guess still follows the order)
};

class AssignmentRelaxation : public NlpProblem {
 public:
  // Throws InputError on bad fixings (index out of range, value not 0 or 1) and what
  // FixedOrderTranscription throws on a bad setup.
  AssignmentRelaxation(const Instance& instance, const RelaxationSetup& setup,
                       const std::vector<AssignmentFixing>& fixings = {});

  // --- NlpProblem
  int num_variables() const override { return num_variables_; }
  int num_constraints() const override { return num_constraints_; }
  void bounds(std::vector<double>& x_lower, std::vector<double>& x_upper, std::vector<double>& g_lower,
              std::vector<double>& g_upper) const override;
  // initial_point_for_order(ascending ids, Uniform), with fixed b at their values.
  std::vector<double> initial_point() const override;
  double objective(const double* x) const override;
  void objective_gradient(const double* x, double* gradient) const override;
  void constraints(const double* x, double* g) const override;
  const SparsityPattern& jacobian_pattern() const override { return jacobian_pattern_; }
  void jacobian_values(const double* x, double* values) const override;
  const SparsityPattern& hessian_pattern() const override { return transcription_.hessian_pattern(); }
  void hessian_values(const double* x, double objective_factor, const double* multipliers,
                      double* values) const override;

  // --- fixings (a branch-and-bound node); replaces all previous fixings
  void set_fixings(const std::vector<AssignmentFixing>& fixings);
  const std::vector<AssignmentFixing>& fixings() const { return fixings_; }
  // Every b fixed to the permutation of `order` (waypoint ids).
  static std::vector<AssignmentFixing> fixings_for_order(const Instance& instance, const std::vector<int>& order);

  // --- initial points
  // The transcription's initial guess for `order` (waypoint ids; the same
  // FixedOrderTranscription code builds it), b as `mode` says; fixed b at their values.
  std::vector<double> initial_point_for_order(const std::vector<int>& order, AssignmentStart mode) const;

  // --- layout
  int num_waypoints() const { return n_; }
  int waypoint_id(int j) const { return ids_[j]; }
  int waypoint_index(int id) const;  // j of an id, or -1
  const FixedOrderTranscription& transcription() const { return transcription_; }
  int assignment_begin() const { return transcription_.num_variables(); }
  int b_index(int visit, int waypoint) const { return assignment_begin() + visit * n_ + waypoint; }
  int visit_row(int visit) const { return transcription_.num_constraints() + visit; }  // sum_j b_kj = 1
  int waypoint_assignment_row(int waypoint) const { return transcription_.num_constraints() + n_ + waypoint; }

  // --- reading a solution
  Eigen::MatrixXd assignment(const double* x) const;  // N x N, (k, j) = b_kj
  struct Fractional {
    int visit = -1, waypoint = -1;
    double value = 0.0;
  };
  // The b_kj closest to 0.5 (ties: the first in row-major order).
  Fractional most_fractional(const double* x) const;
  bool is_integral(const double* x, double tolerance = 1e-6) const;
  // The order (waypoint ids) when b is integral within `tolerance` (and so, with the
  // assignment rows satisfied, a permutation); nothing otherwise.
  std::optional<std::vector<int>> order(const double* x, double tolerance = 1e-6) const;

 private:
  void build_jacobian_pattern();

  Instance instance_;
  RelaxationSetup setup_;
  std::vector<int> ids_;       // waypoint ids, ascending: j -> id
  std::vector<Vec2> points_;   // p_j
  int n_ = 0;
  FixedOrderTranscription transcription_;  // placeholder order: visit k targets points_[k]
  int num_variables_ = 0, num_constraints_ = 0;
  SparsityPattern jacobian_pattern_;
  std::vector<AssignmentFixing> fixings_;
  std::vector<double> b_lower_, b_upper_;  // N*N
};

}  // namespace multigoal
