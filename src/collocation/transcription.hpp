#pragma once
// Fifth-degree Gauss-Lobatto transcription of the fixed-order problem (docs/formulation.md,
// sections 2-3) into an NlpProblem.
//
// Conventions (docs/numerics.md, Transcription):
// - The control is the joint acceleration qdd; torques follow from the inverse dynamics,
//   so the dynamics qdot = qd, qddot = u are linear and the only nonlinearity in the
//   defects is the product with the free phase duration.
// - Phase k (k = 0..N) runs from the k-th to the (k+1)-th visit (start and goal count as
//   visits), has a free duration h_k >= min_phase_duration and S_k equal segments (S_k =
//   `segments` unless `phase_segments` says otherwise: mesh refinement gives each phase
//   its own count).
// - The state (q1, q2, qd1, qd2) lives on the nodes tau = -1, 0, 1 of every segment;
//   neighbouring segments and phases share their end node, so position and velocity are
//   continuous. Controls live on the five points of every segment; segments of one phase
//   share their end control, phases do not (the torque may jump at a waypoint, as the
//   optimality conditions of an interior point constraint allow).
// - Joint limits of the robot (docs/formulation.md, section 1b) hold at nine points of every
//   segment: the five points and the four midpoints between them. Speed and angle limits
//   are bounds of the node states; every other check is a row. Between the checks the
//   interpolant may still cross a limit (most where a torque leaves its bound); mesh
//   refinement measures that and refines.
// - Variables are ordered: durations, then node states, then controls phase by phase.

#include <vector>

#include <Eigen/Core>

#include "collocation/sampled_trajectory.hpp"
#include "model/robot_model.hpp"
#include "nlp/nlp_problem.hpp"

namespace multigoal {

struct TranscriptionSetup {
  RobotParams robot;
  Vec2 start_q{};                  // joint angles at t = 0 (velocity zero)
  Elbow elbow = Elbow::Down;       // branch used for the initial guess
  // Per visit, the branch of the initial guess there (empty: `elbow` everywhere). With
  // position limits the guess takes, on that branch, the configuration within the limits
  // nearest the previous one, or the other branch's when none fits.
  std::vector<Elbow> visit_elbows;
  std::vector<Vec2> visit_points;  // waypoints in visit order
  Vec2 goal{};
  double t_final = 0.0;
  int segments = 4;                // S, per phase
  std::vector<int> phase_segments; // S_k for each phase; empty: `segments` for every phase
  double min_phase_duration = 0.02;
  // Phase durations for the initial guess, e.g. the energy surrogate's; used when there is
  // one per phase, each finite and positive, summing to t_final (1e-9 relative); otherwise
  // the durations come from a minimum-jerk profile along the path.
  std::vector<double> initial_durations;
};

class FixedOrderTranscription : public NlpProblem {
 public:
  explicit FixedOrderTranscription(const TranscriptionSetup& setup);

  // --- NlpProblem
  int num_variables() const override { return num_variables_; }
  int num_constraints() const override { return num_constraints_; }
  void bounds(std::vector<double>& x_lower, std::vector<double>& x_upper, std::vector<double>& g_lower,
              std::vector<double>& g_upper) const override;
  std::vector<double> initial_point() const override { return initial_guess_; }
  double objective(const double* x) const override;
  void objective_gradient(const double* x, double* gradient) const override;
  void constraints(const double* x, double* g) const override;
  const SparsityPattern& jacobian_pattern() const override { return jacobian_pattern_; }
  void jacobian_values(const double* x, double* values) const override;
  const SparsityPattern& hessian_pattern() const override { return hessian_pattern_; }
  void hessian_values(const double* x, double objective_factor, const double* multipliers,
                      double* values) const override;

  // --- layout
  const TranscriptionSetup& setup() const { return setup_; }
  int num_phases() const { return num_phases_; }
  int num_nodes() const { return num_nodes_; }
  int duration_index(int phase) const { return phase; }
  // component 0, 1: q1, q2; 2, 3: qd1, qd2
  int state_index(int node, int component) const { return num_phases_ + 4 * node + component; }
  // point 0..4S of the phase; component 0, 1: qdd1, qdd2
  int control_index(int phase, int point, int component) const {
    return controls_begin_ + (first_point_[phase] + point) * 2 + component;
  }
  int segments_in(int phase) const { return segments_[phase]; }
  // Node index of the start of `phase`; the phase's nodes run to first_node(phase + 1).
  int first_node(int phase) const { return 2 * first_segment_[phase]; }
  // Whether every phase has the same number of segments (setup().segments).
  bool uniform_mesh() const;
  // Constraint row of the defect at collocation point `collocation` (0, 1) of segment
  // `segment` of `phase`, component 0, 1 (q1, q2) or 2, 3 (qd1, qd2): rows run phase by
  // phase, segment by segment, as build_defects adds them.
  int defect_row(int phase, int segment, int collocation, int component) const {
    return ((first_segment_[phase] + segment) * 2 + collocation) * 4 + component;
  }
  // Constraint rows of the waypoint of visit k (x then y); the goal's rows follow the last visit.
  int waypoint_row(int visit) const { return waypoint_rows_begin_ + 2 * visit; }
  // The limit rows (torque at every control point, speed and angle at the two collocation
  // points of every segment; at the nodes speed and angle limits are variable bounds) sit
  // between the waypoint rows and the duration-sum row, which stays the last row.
  int limit_rows_begin() const { return limit_rows_begin_; }
  int num_limit_rows() const { return num_limit_rows_; }

  // --- reading a solution
  std::vector<double> phase_durations(const double* x) const;
  std::vector<double> passage_times(const double* x) const;  // one per visit
  // The elbow branch at each visit: down where sin q2 >= 0 (docs/formulation.md, section 1).
  std::vector<Elbow> visit_elbows(const double* x) const;
  // Samples of the collocation interpolant, uniform over [0, t_final], both ends included.
  SampledTrajectory sample(const double* x, int samples) const;

  // The collocation interpolant of `phase` at `local_time` in [0, h_phase]: quintic Hermite
  // positions and velocities, qdd the derivative of the velocity interpolant (which equals
  // the quartic through the five controls of the segment), q_rate the derivative of the
  // position interpolant (equal to qd only at the five points: the difference is the
  // transcription's defect between them).
  struct InterpolantPoint {
    Vec2 q, qd, qdd, q_rate;
  };
  InterpolantPoint interpolate(const double* x, int phase, double local_time) const;
  // The same at local time tau in [-1, 1] of segment `segment` of `phase`.
  InterpolantPoint interpolate_segment(const double* x, int phase, int segment, double tau) const;
  // Torque of the inverse dynamics at an interpolant point.
  Vec2 torque(const InterpolantPoint& point) const { return robot_.inverse_dynamics(point.q, point.qd, point.qdd); }

 private:
  struct DefectTerm {
    int var;
    double c0, c1, c2;  // coefficient c0 + c1 H + c2 H^2, H = segment length
  };
  struct DefectRow {
    int phase;
    std::vector<DefectTerm> terms;
    std::vector<int> hessian_hz;  // per term: index of (h, var) in the Hessian, or -1
    int hessian_hh = -1;
  };
  // The joint point y = (q1, q2, qd1, qd2, qdd1, qdd2) at one of a segment's five points
  // as y = (P0 + H P1) z of the local variables z (H the segment length). q1 is mapped
  // only where something depends on it (gravity, a joint-1 position limit); otherwise its
  // row is zero and its variables stay out of the point.
  struct PointMap {
    int phase = 0;
    std::vector<int> vars;                  // global indices of the local variables 1..n
    Eigen::Matrix<double, 6, Eigen::Dynamic> P0, P1;
    Eigen::MatrixXi hessian_index;          // (1+n) x (1+n), symmetric; local 0 is h
  };
  struct CostPoint : PointMap {
    double weight = 0.0;                    // Lobatto weight (segment of unit length)
  };
  // One limit row: lower <= f(y) <= upper with f the torque of a joint, or the speed or
  // angle of a joint (a component of y).
  enum class LimitKind { Torque, Speed, Position };
  struct LimitRow {
    LimitKind kind;
    int joint;
    double lower, upper;
    std::vector<int> locals;  // local variables (0-based into vars) the row depends on
  };
  struct LimitPoint : PointMap {
    std::vector<LimitRow> rows;  // consecutive constraint rows from first_row
    int first_row = 0;
  };
  struct PointConstraint {  // FK(q(node)) = target
    int node;
    Vec2 target;
    int hessian[3];  // (q1,q1), (q2,q1), (q2,q2)
  };

  // y_component += (c0 + c1 H) x_var
  struct PointTerm {
    int component, var;
    double c0, c1;
  };
  // The map of the terms: variables in order of first appearance.
  static PointMap assemble_point(int phase, const std::vector<PointTerm>& terms);
  PointMap map_point(int phase, int segment, int point, bool with_q1) const;
  // The same at any local time tau of the segment: q and qd from the quintic Hermite
  // interpolants, qdd from the quartic through the segment's five controls.
  PointMap map_point_at(int phase, int segment, double tau, bool with_q1) const;
  void build_defects();
  void build_cost_points();
  void build_point_constraints();
  void build_limit_points();
  void build_patterns();
  void build_initial_guess();
  double segment_length(const double* x, int phase) const { return x[duration_index(phase)] / segments_[phase]; }

  TranscriptionSetup setup_;
  RobotModel robot_;
  int num_phases_ = 0, num_nodes_ = 0, controls_begin_ = 0, num_variables_ = 0;
  int num_constraints_ = 0, waypoint_rows_begin_ = 0;
  bool cost_uses_q1_ = false;  // gravity makes the torque depend on q1
  std::vector<int> segments_;       // S_k per phase
  std::vector<int> first_segment_;  // per phase and one past the last: segments before it
  std::vector<int> first_point_;    // per phase: control points before it
  std::vector<DefectRow> defects_;
  std::vector<CostPoint> cost_points_;
  std::vector<PointConstraint> point_constraints_;  // visits, then the goal
  std::vector<LimitPoint> limit_points_;
  int limit_rows_begin_ = 0, num_limit_rows_ = 0;
  SparsityPattern jacobian_pattern_, hessian_pattern_;
  std::vector<double> initial_guess_;
};

}  // namespace multigoal
