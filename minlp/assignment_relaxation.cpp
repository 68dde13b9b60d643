#include "minlp/assignment_relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "model/robot_model.hpp"
#include "solve/fixed_order_solver.hpp"  // fixed_order_option_table

namespace multigoal {

const OptionTable<RelaxationSetup>& relaxation_setup_option_table() {
  const auto& fixed = fixed_order_option_table();
  static const OptionTable<RelaxationSetup> table =
      OptionTable<RelaxationSetup>()
          .same_as(fixed.spec("segments"), &RelaxationSetup::segments)
          .same_as(fixed.spec("min_phase_duration"), &RelaxationSetup::min_phase_duration);
  return table;
}

namespace {

std::vector<int> ascending_ids(const Instance& instance) {
  std::vector<int> ids;
  for (const auto& w : instance.waypoints) ids.push_back(w.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

// The same setup solve_fixed_order builds for `order`.
TranscriptionSetup make_setup(const Instance& instance, const RelaxationSetup& relaxation,
                              const std::vector<int>& order) {
  TranscriptionSetup setup;
  setup.robot = instance.robot;
  setup.start_q = start_configuration(instance);
  setup.elbow = instance.elbow;
  for (int id : order) {
    const int i = instance.index_of(id);
    if (i < 0) throw InputError("relaxation: unknown waypoint id " + std::to_string(id));
    setup.visit_points.push_back(instance.waypoints[i].p);
  }
  setup.goal = instance.goal;
  setup.t_final = instance.t_final;
  setup.segments = relaxation.segments;
  setup.min_phase_duration = relaxation.min_phase_duration;
  return setup;
}

}  // namespace

AssignmentRelaxation::AssignmentRelaxation(const Instance& instance, const RelaxationSetup& setup,
                                           const std::vector<AssignmentFixing>& fixings)
    : instance_(instance),
      setup_(setup),
      ids_(ascending_ids(instance)),
      n_(static_cast<int>(ids_.size())),
      transcription_(make_setup(instance, setup, ids_)) {
  for (int id : ids_) points_.push_back(instance.waypoints[instance.index_of(id)].p);
  num_variables_ = transcription_.num_variables() + n_ * n_;
  num_constraints_ = transcription_.num_constraints() + 2 * n_;
  build_jacobian_pattern();
  set_fixings(fixings);
}

void AssignmentRelaxation::build_jacobian_pattern() {
  jacobian_pattern_ = transcription_.jacobian_pattern();
  auto& J = jacobian_pattern_;
  // Waypoint rows: -p_j[c] b_kj.
  for (int k = 0; k < n_; ++k)
    for (int c = 0; c < 2; ++c)
      for (int j = 0; j < n_; ++j) {
        J.rows.push_back(transcription_.waypoint_row(k) + c);
        J.cols.push_back(b_index(k, j));
      }
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j) {
      J.rows.push_back(visit_row(k));
      J.cols.push_back(b_index(k, j));
    }
  for (int j = 0; j < n_; ++j)
    for (int k = 0; k < n_; ++k) {
      J.rows.push_back(waypoint_assignment_row(j));
      J.cols.push_back(b_index(k, j));
    }
}

void AssignmentRelaxation::set_fixings(const std::vector<AssignmentFixing>& fixings) {
  b_lower_.assign(n_ * n_, 0.0);
  b_upper_.assign(n_ * n_, 1.0);
  for (const auto& f : fixings) {
    if (f.visit < 0 || f.visit >= n_ || f.waypoint < 0 || f.waypoint >= n_)
      throw InputError("relaxation: fixing (" + std::to_string(f.visit) + ", " + std::to_string(f.waypoint) +
                       ") out of range for " + std::to_string(n_) + " waypoints");
    if (f.value != 0.0 && f.value != 1.0)
      throw InputError("relaxation: a fixing's value must be 0 or 1, got " + std::to_string(f.value));
    b_lower_[f.visit * n_ + f.waypoint] = b_upper_[f.visit * n_ + f.waypoint] = f.value;
  }
  fixings_ = fixings;
}

std::vector<AssignmentFixing> AssignmentRelaxation::fixings_for_order(const Instance& instance,
                                                                      const std::vector<int>& order) {
  check_visit_order(instance, order);
  const std::vector<int> ids = ascending_ids(instance);
  std::vector<AssignmentFixing> f;
  const int n = static_cast<int>(ids.size());
  for (int k = 0; k < n; ++k) {
    const int jk = static_cast<int>(std::lower_bound(ids.begin(), ids.end(), order[k]) - ids.begin());
    for (int j = 0; j < n; ++j) f.push_back({k, j, j == jk ? 1.0 : 0.0});
  }
  return f;
}

int AssignmentRelaxation::waypoint_index(int id) const {
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  return it != ids_.end() && *it == id ? static_cast<int>(it - ids_.begin()) : -1;
}

void AssignmentRelaxation::bounds(std::vector<double>& xl, std::vector<double>& xu, std::vector<double>& gl,
                                  std::vector<double>& gu) const {
  transcription_.bounds(xl, xu, gl, gu);
  xl.insert(xl.end(), b_lower_.begin(), b_lower_.end());
  xu.insert(xu.end(), b_upper_.begin(), b_upper_.end());
  gl.insert(gl.end(), 2 * n_, 1.0);
  gu.insert(gu.end(), 2 * n_, 1.0);
}

std::vector<double> AssignmentRelaxation::initial_point() const {
  return initial_point_for_order(ids_, AssignmentStart::Uniform);
}

std::vector<double> AssignmentRelaxation::initial_point_for_order(const std::vector<int>& order,
                                                                  AssignmentStart mode) const {
  check_visit_order(instance_, order);
  const FixedOrderTranscription guess(make_setup(instance_, setup_, order));
  std::vector<double> x = guess.initial_point();  // same layout: same N and S
  x.resize(num_variables_, 0.0);
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j) {
      double v = mode == AssignmentStart::Uniform ? 1.0 / n_ : (ids_[j] == order[k] ? 1.0 : 0.0);
      x[b_index(k, j)] = std::clamp(v, b_lower_[k * n_ + j], b_upper_[k * n_ + j]);
    }
  return x;
}

double AssignmentRelaxation::objective(const double* x) const { return transcription_.objective(x); }

void AssignmentRelaxation::objective_gradient(const double* x, double* gradient) const {
  transcription_.objective_gradient(x, gradient);
  std::fill(gradient + assignment_begin(), gradient + num_variables_, 0.0);
}

void AssignmentRelaxation::constraints(const double* x, double* g) const {
  transcription_.constraints(x, g);
  const double* b = x + assignment_begin();
  for (int k = 0; k < n_; ++k) {
    // The transcription subtracted the placeholder target points_[k]; put it back and
    // subtract sum_j b_kj p_j instead.
    for (int c = 0; c < 2; ++c) {
      double target = 0.0;
      for (int j = 0; j < n_; ++j) target += b[k * n_ + j] * points_[j][c];
      g[transcription_.waypoint_row(k) + c] += points_[k][c] - target;
    }
  }
  for (int k = 0; k < n_; ++k) {
    double sum = 0.0;
    for (int j = 0; j < n_; ++j) sum += b[k * n_ + j];
    g[visit_row(k)] = sum;
  }
  for (int j = 0; j < n_; ++j) {
    double sum = 0.0;
    for (int k = 0; k < n_; ++k) sum += b[k * n_ + j];
    g[waypoint_assignment_row(j)] = sum;
  }
}

void AssignmentRelaxation::jacobian_values(const double* x, double* values) const {
  transcription_.jacobian_values(x, values);
  // The appended entries, in build_jacobian_pattern's order; all constant.
  double* v = values + transcription_.jacobian_pattern().nonzeros();
  for (int k = 0; k < n_; ++k)
    for (int c = 0; c < 2; ++c)
      for (int j = 0; j < n_; ++j) *v++ = -points_[j][c];
  std::fill(v, v + 2 * n_ * n_, 1.0);
}

void AssignmentRelaxation::hessian_values(const double* x, double objective_factor, const double* multipliers,
                                          double* values) const {
  // The transcription reads only its own rows' multipliers; b enters linearly.
  transcription_.hessian_values(x, objective_factor, multipliers, values);
}

Eigen::MatrixXd AssignmentRelaxation::assignment(const double* x) const {
  Eigen::MatrixXd b(n_, n_);
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j) b(k, j) = x[b_index(k, j)];
  return b;
}

AssignmentRelaxation::Fractional AssignmentRelaxation::most_fractional(const double* x) const {
  Fractional best;
  double best_distance = 2.0;
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j) {
      const double v = x[b_index(k, j)];
      const double d = std::abs(v - 0.5);
      if (d < best_distance) {
        best_distance = d;
        best = {k, j, v};
      }
    }
  return best;
}

bool AssignmentRelaxation::is_integral(const double* x, double tolerance) const {
  for (int i = 0; i < n_ * n_; ++i) {
    const double v = x[assignment_begin() + i];
    if (std::min(std::abs(v), std::abs(v - 1.0)) > tolerance) return false;
  }
  return true;
}

std::optional<std::vector<int>> AssignmentRelaxation::order(const double* x, double tolerance) const {
  if (!is_integral(x, tolerance)) return std::nullopt;
  std::vector<int> order;
  std::vector<bool> used(n_, false);
  for (int k = 0; k < n_; ++k) {
    int chosen = -1;
    for (int j = 0; j < n_; ++j)
      if (x[b_index(k, j)] > 0.5) {
        if (chosen >= 0) return std::nullopt;  // two waypoints in one visit
        chosen = j;
      }
    if (chosen < 0 || used[chosen]) return std::nullopt;
    used[chosen] = true;
    order.push_back(ids_[chosen]);
  }
  return order;
}

}  // namespace multigoal
