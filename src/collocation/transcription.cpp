#include "collocation/transcription.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "collocation/clamped_spline.hpp"
#include "collocation/gauss_lobatto.hpp"
#include "model/torque_effort.hpp"

namespace multigoal {

namespace {
constexpr double kInfinity = 2e19;  // Ipopt treats |bound| >= 1e19 as none

std::pair<int, int> lower(int a, int b) { return a >= b ? std::make_pair(a, b) : std::make_pair(b, a); }
}  // namespace

FixedOrderTranscription::FixedOrderTranscription(const TranscriptionSetup& setup)
    : setup_(setup), robot_(setup.robot) {
  if (setup_.segments < 1) throw std::invalid_argument("transcription: segments must be >= 1");
  if (!(setup_.t_final > 0.0)) throw std::invalid_argument("transcription: t_final must be > 0");
  num_phases_ = static_cast<int>(setup_.visit_points.size()) + 1;
  if (setup_.min_phase_duration * num_phases_ >= setup_.t_final)
    throw std::invalid_argument("transcription: min_phase_duration * phases must be < t_final");
  if (setup_.phase_segments.empty()) setup_.phase_segments.assign(num_phases_, setup_.segments);
  if (static_cast<int>(setup_.phase_segments.size()) != num_phases_)
    throw std::invalid_argument("transcription: phase_segments needs one count per phase");
  segments_ = setup_.phase_segments;
  first_segment_ = {0};
  first_point_ = {0};
  for (int S : segments_) {
    if (S < 1) throw std::invalid_argument("transcription: segments must be >= 1");
    first_segment_.push_back(first_segment_.back() + S);
    first_point_.push_back(first_point_.back() + 4 * S + 1);
  }
  num_nodes_ = 2 * first_segment_.back() + 1;
  controls_begin_ = num_phases_ + 4 * num_nodes_;
  num_variables_ = controls_begin_ + first_point_.back() * 2;
  build_defects();
  build_cost_points();
  build_point_constraints();
  build_limit_points();
  num_constraints_ = limit_rows_begin_ + num_limit_rows_ + 1;  // + sum of durations
  build_patterns();
  build_initial_guess();
}

bool FixedOrderTranscription::uniform_mesh() const {
  return std::all_of(segments_.begin(), segments_.end(), [&](int S) { return S == setup_.segments; });
}

void FixedOrderTranscription::build_defects() {
  for (int p = 0; p < num_phases_; ++p) {
    const int S = segments_[p];
    for (int s = 0; s < S; ++s) {
      const int n0 = first_node(p) + 2 * s;
      const int node[3] = {n0, n0 + 1, n0 + 2};
      const int point[3] = {4 * s, 4 * s + 2, 4 * s + 4};  // controls at the nodes
      for (int d = 0; d < 2; ++d) {
        const auto& C = gl5::kDefect[d].C;
        const auto& E = gl5::kDefect[d].E;
        const auto& A = gl5::kInterpolation[d].A;
        const auto& B = gl5::kInterpolation[d].B;
        const double ec = gl5::kDefectCollocationWeight;
        const int collocation_point = 4 * s + 1 + 2 * d;
        for (int comp = 0; comp < 4; ++comp) {
          const int joint = comp % 2;
          std::map<int, DefectTerm> terms;
          auto add = [&](int var, double c0, double c1, double c2) {
            auto [it, fresh] = terms.try_emplace(var, DefectTerm{var, 0.0, 0.0, 0.0});
            (void)fresh;
            it->second.c0 += c0;
            it->second.c1 += c1;
            it->second.c2 += c2;
          };
          if (comp < 2) {
            // position: f = qd, and f at the collocation point is the interpolated qd,
            // itself A.qd + H B.qdd, hence the H^2 terms.
            for (int i = 0; i < 3; ++i) {
              add(state_index(node[i], joint), C[i], 0.0, 0.0);
              add(state_index(node[i], 2 + joint), 0.0, E[i] + ec * A[i], 0.0);
              add(control_index(p, point[i], joint), 0.0, 0.0, ec * B[i]);
            }
          } else {
            // velocity: f = qdd, the control, which is a variable at the collocation point.
            for (int i = 0; i < 3; ++i) {
              add(state_index(node[i], 2 + joint), C[i], 0.0, 0.0);
              add(control_index(p, point[i], joint), 0.0, E[i], 0.0);
            }
            add(control_index(p, collocation_point, joint), 0.0, ec, 0.0);
          }
          DefectRow row;
          row.phase = p;
          for (const auto& [var, term] : terms) row.terms.push_back(term);
          defects_.push_back(std::move(row));
        }
      }
    }
  }
}

FixedOrderTranscription::PointMap FixedOrderTranscription::map_point(int p, int s, int m, bool with_q1) const {
  const int n0 = first_node(p) + 2 * s;
  const int node[3] = {n0, n0 + 1, n0 + 2};
  const int point[3] = {4 * s, 4 * s + 2, 4 * s + 4};
  // Each y component is a list of terms (component, var, c0, c1): y = sum (c0 + c1 H) z_var.
  std::vector<PointTerm> y[6];
  if (m % 2 == 0) {
    const int n = node[m / 2];
    if (with_q1) y[0] = {{0, state_index(n, 0), 1.0, 0.0}};
    y[1] = {{1, state_index(n, 1), 1.0, 0.0}};
    y[2] = {{2, state_index(n, 2), 1.0, 0.0}};
    y[3] = {{3, state_index(n, 3), 1.0, 0.0}};
  } else {
    const auto& A = gl5::kInterpolation[m / 2].A;
    const auto& B = gl5::kInterpolation[m / 2].B;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) {
        if (j == 0 && !with_q1) continue;
        y[j].push_back({j, state_index(node[i], j), A[i], 0.0});
        y[j].push_back({j, state_index(node[i], 2 + j), 0.0, B[i]});
      }
      for (int j = 0; j < 2; ++j) {
        y[2 + j].push_back({2 + j, state_index(node[i], 2 + j), A[i], 0.0});
        y[2 + j].push_back({2 + j, control_index(p, point[i], j), 0.0, B[i]});
      }
    }
  }
  const int pt = 4 * s + m;
  y[4] = {{4, control_index(p, pt, 0), 1.0, 0.0}};
  y[5] = {{5, control_index(p, pt, 1), 1.0, 0.0}};

  std::vector<PointTerm> terms;  // component by component: the variables' order as before
  for (const auto& component : y) terms.insert(terms.end(), component.begin(), component.end());
  return assemble_point(p, terms);
}

FixedOrderTranscription::PointMap FixedOrderTranscription::map_point_at(int p, int s, double tau, bool with_q1) const {
  const int n0 = first_node(p) + 2 * s;
  // Basis values of the Hermite interpolant: value i (coefficient of y_i) and slope i
  // (coefficient of dy/dtau_i), read off by interpolating unit data.
  std::array<double, 3> value_basis{}, slope_basis{};
  for (int i = 0; i < 3; ++i) {
    std::array<double, 3> unit{};
    unit[i] = 1.0;
    value_basis[i] = gl5::hermite_quintic(unit, {0.0, 0.0, 0.0}, tau).value;
    slope_basis[i] = gl5::hermite_quintic({0.0, 0.0, 0.0}, unit, tau).value;
  }
  // Lagrange basis of the quartic through the five points.
  std::array<double, 5> lagrange{};
  for (int m = 0; m < 5; ++m) {
    double l = 1.0;
    for (int k = 0; k < 5; ++k)
      if (k != m) l *= (tau - gl5::kPointTau[k]) / (gl5::kPointTau[m] - gl5::kPointTau[k]);
    lagrange[m] = l;
  }
  std::vector<PointTerm> terms;
  auto add = [&](int component, int var, double c0, double c1) { terms.push_back({component, var, c0, c1}); };
  for (int i = 0; i < 3; ++i) {
    const int node = n0 + i;
    for (int j = 0; j < 2; ++j) {
      // dq/dtau = (H/2) qd and dqd/dtau = (H/2) qdd at the nodes.
      if (j == 1 || with_q1) {
        add(j, state_index(node, j), value_basis[i], 0.0);
        add(j, state_index(node, 2 + j), 0.0, 0.5 * slope_basis[i]);
      }
      add(2 + j, state_index(node, 2 + j), value_basis[i], 0.0);
      add(2 + j, control_index(p, 4 * s + 2 * i, j), 0.0, 0.5 * slope_basis[i]);
    }
  }
  for (int m = 0; m < 5; ++m)
    for (int j = 0; j < 2; ++j) add(4 + j, control_index(p, 4 * s + m, j), lagrange[m], 0.0);
  return assemble_point(p, terms);
}

FixedOrderTranscription::PointMap FixedOrderTranscription::assemble_point(int phase, const std::vector<PointTerm>& terms) {
  PointMap map;
  map.phase = phase;
  for (const auto& t : terms)
    if (std::find(map.vars.begin(), map.vars.end(), t.var) == map.vars.end()) map.vars.push_back(t.var);
  const int n = static_cast<int>(map.vars.size());
  map.P0 = Eigen::MatrixXd::Zero(6, n);
  map.P1 = Eigen::MatrixXd::Zero(6, n);
  for (const auto& t : terms) {
    const int local = static_cast<int>(std::find(map.vars.begin(), map.vars.end(), t.var) - map.vars.begin());
    map.P0(t.component, local) += t.c0;
    map.P1(t.component, local) += t.c1;
  }
  return map;
}

void FixedOrderTranscription::build_cost_points() {
  cost_uses_q1_ = setup_.robot.gravity != 0.0;
  for (int p = 0; p < num_phases_; ++p) {
    for (int s = 0; s < segments_[p]; ++s) {
      for (int m = 0; m < 5; ++m) {
        CostPoint cp;
        static_cast<PointMap&>(cp) = map_point(p, s, m, cost_uses_q1_);
        cp.weight = gl5::kQuadratureWeight[m];
        cost_points_.push_back(std::move(cp));
      }
    }
  }
}

void FixedOrderTranscription::build_limit_points() {
  const JointLimits& lim = setup_.robot.limits;
  limit_rows_begin_ = waypoint_rows_begin_ + 2 * num_phases_;
  int row = limit_rows_begin_;
  const bool with_q1 = cost_uses_q1_ || std::isfinite(lim.position_lower[0]) || std::isfinite(lim.position_upper[0]);
  auto bound = [](double v) { return std::clamp(v, -kInfinity, kInfinity); };
  for (int p = 0; p < num_phases_; ++p) {
    const int S = segments_[p];
    for (int s = 0; s < S; ++s) {
      // A segment's end point is the next segment's first inside a phase (shared control),
      // so only the phase's last segment has a row there. Checks 0, 2, 4, 6, 8 are the
      // five points, the odd ones the midpoints between them.
      for (int check = 0; check < (s + 1 == S ? 9 : 8); ++check) {
        LimitPoint lp;
        const bool node = check % 4 == 0;  // speed and angle there are bounded variables
        for (int j = 0; j < 2; ++j)
          if (std::isfinite(lim.torque[j])) lp.rows.push_back({LimitKind::Torque, j, -lim.torque[j], lim.torque[j], {}});
        if (!node) {
          for (int j = 0; j < 2; ++j)
            if (std::isfinite(lim.speed[j])) lp.rows.push_back({LimitKind::Speed, j, -lim.speed[j], lim.speed[j], {}});
          for (int j = 0; j < 2; ++j)
            if (std::isfinite(lim.position_lower[j]) || std::isfinite(lim.position_upper[j]))
              lp.rows.push_back({LimitKind::Position, j, bound(lim.position_lower[j]), bound(lim.position_upper[j]), {}});
        }
        if (lp.rows.empty()) continue;
        if (check % 2 == 0) {
          static_cast<PointMap&>(lp) = map_point(p, s, check / 2, with_q1);
        } else {
          const double tau = 0.5 * (gl5::kPointTau[check / 2] + gl5::kPointTau[check / 2 + 1]);
          static_cast<PointMap&>(lp) = map_point_at(p, s, tau, with_q1);
        }
        const int n = static_cast<int>(lp.vars.size());
        for (auto& r : lp.rows) {
          const int component = r.kind == LimitKind::Speed ? 2 + r.joint : r.joint;
          for (int i = 0; i < n; ++i)
            if (r.kind == LimitKind::Torque || lp.P0(component, i) != 0.0 || lp.P1(component, i) != 0.0)
              r.locals.push_back(i);
        }
        lp.first_row = row;
        row += static_cast<int>(lp.rows.size());
        limit_points_.push_back(std::move(lp));
      }
    }
  }
  num_limit_rows_ = row - limit_rows_begin_;
}

void FixedOrderTranscription::build_point_constraints() {
  waypoint_rows_begin_ = static_cast<int>(defects_.size());
  for (int k = 0; k < num_phases_; ++k) {
    const int node = first_node(k + 1);  // end of phase k
    const Vec2 target = k + 1 < num_phases_ ? setup_.visit_points[k] : setup_.goal;
    point_constraints_.push_back({node, target, {-1, -1, -1}});
  }
}

void FixedOrderTranscription::build_patterns() {
  // Jacobian, row by row in constraint order.
  auto& J = jacobian_pattern_;
  int row = 0;
  for (const auto& d : defects_) {
    J.rows.push_back(row);
    J.cols.push_back(duration_index(d.phase));
    for (const auto& t : d.terms) {
      J.rows.push_back(row);
      J.cols.push_back(t.var);
    }
    ++row;
  }
  for (const auto& pc : point_constraints_) {
    for (int r = 0; r < 2; ++r, ++row) {
      J.rows.push_back(row);
      J.cols.push_back(state_index(pc.node, 0));
      J.rows.push_back(row);
      J.cols.push_back(state_index(pc.node, 1));
    }
  }
  for (const auto& lp : limit_points_) {
    for (const auto& r : lp.rows) {
      J.rows.push_back(row);
      J.cols.push_back(duration_index(lp.phase));
      for (int i : r.locals) {
        J.rows.push_back(row);
        J.cols.push_back(lp.vars[i]);
      }
      ++row;
    }
  }
  for (int p = 0; p < num_phases_; ++p) {
    J.rows.push_back(row);
    J.cols.push_back(duration_index(p));
  }

  // Hessian: collect every lower-triangle pair as a column of its row, then number them
  // in (row, column) order. Rows are short (a few dozen entries), so sorting each row and
  // searching within it is far cheaper than sorting and searching one list of all pairs.
  std::vector<std::vector<int>> columns(num_variables_);
  auto add = [&columns](int a, int b) {
    const auto [r, c] = lower(a, b);
    columns[r].push_back(c);
  };
  for (const auto& d : defects_) {
    const int h = duration_index(d.phase);
    for (const auto& t : d.terms) {
      if (t.c1 != 0.0 || t.c2 != 0.0) add(h, t.var);
      if (t.c2 != 0.0) add(h, h);
    }
  }
  // A point's h and local variables, every pair among them (into one buffer reused by
  // the thousands of points).
  std::vector<int> g;
  auto point_globals = [this, &g](const PointMap& m) {
    g.assign(1, duration_index(m.phase));
    g.insert(g.end(), m.vars.begin(), m.vars.end());
  };
  auto add_point_pairs = [&](const PointMap& m) {
    point_globals(m);
    for (std::size_t a = 0; a < g.size(); ++a)
      for (std::size_t b = 0; b <= a; ++b) add(g[a], g[b]);
  };
  for (const auto& cp : cost_points_) add_point_pairs(cp);
  for (const auto& lp : limit_points_) add_point_pairs(lp);
  for (const auto& pc : point_constraints_) {
    const int i1 = state_index(pc.node, 0), i2 = state_index(pc.node, 1);
    add(i1, i1);
    add(i2, i1);
    add(i2, i2);
  }
  std::vector<int> row_start(num_variables_ + 1, 0);
  for (int r = 0; r < num_variables_; ++r) {
    std::vector<int>& row = columns[r];
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    row_start[r + 1] = row_start[r] + static_cast<int>(row.size());
    for (int c : row) {
      hessian_pattern_.rows.push_back(r);
      hessian_pattern_.cols.push_back(c);
    }
  }
  auto index = [&columns, &row_start](int a, int b) {
    const auto [r, c] = lower(a, b);
    const std::vector<int>& row = columns[r];
    return row_start[r] + static_cast<int>(std::lower_bound(row.begin(), row.end(), c) - row.begin());
  };
  for (auto& d : defects_) {
    const int h = duration_index(d.phase);
    for (const auto& t : d.terms) d.hessian_hz.push_back(t.c1 != 0.0 || t.c2 != 0.0 ? index(h, t.var) : -1);
    for (const auto& t : d.terms)
      if (t.c2 != 0.0) d.hessian_hh = index(h, h);
  }
  auto index_point = [&](PointMap& m) {
    point_globals(m);
    const int n = static_cast<int>(g.size());
    m.hessian_index.resize(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b <= a; ++b) m.hessian_index(a, b) = m.hessian_index(b, a) = index(g[a], g[b]);
  };
  for (auto& cp : cost_points_) index_point(cp);
  for (auto& lp : limit_points_) index_point(lp);
  for (auto& pc : point_constraints_) {
    const int i1 = state_index(pc.node, 0), i2 = state_index(pc.node, 1);
    pc.hessian[0] = index(i1, i1);
    pc.hessian[1] = index(i2, i1);
    pc.hessian[2] = index(i2, i2);
  }
}

void FixedOrderTranscription::bounds(std::vector<double>& xl, std::vector<double>& xu, std::vector<double>& gl,
                                     std::vector<double>& gu) const {
  xl.assign(num_variables_, -kInfinity);
  xu.assign(num_variables_, kInfinity);
  for (int p = 0; p < num_phases_; ++p) {
    xl[duration_index(p)] = setup_.min_phase_duration;
    xu[duration_index(p)] = setup_.t_final;
  }
  // Speed and angle limits at the nodes; the fixings below (start, final rest) win.
  const JointLimits& lim = setup_.robot.limits;
  for (int node = 0; node < num_nodes_; ++node)
    for (int j = 0; j < 2; ++j) {
      xl[state_index(node, j)] = std::max(-kInfinity, lim.position_lower[j]);
      xu[state_index(node, j)] = std::min(kInfinity, lim.position_upper[j]);
      xl[state_index(node, 2 + j)] = std::max(-kInfinity, -lim.speed[j]);
      xu[state_index(node, 2 + j)] = std::min(kInfinity, lim.speed[j]);
    }
  for (int j = 0; j < 2; ++j) {
    xl[state_index(0, j)] = xu[state_index(0, j)] = setup_.start_q[j];
    xl[state_index(0, 2 + j)] = xu[state_index(0, 2 + j)] = 0.0;
    xl[state_index(num_nodes_ - 1, 2 + j)] = xu[state_index(num_nodes_ - 1, 2 + j)] = 0.0;
  }
  gl.assign(num_constraints_, 0.0);
  gu.assign(num_constraints_, 0.0);
  for (const auto& lp : limit_points_)
    for (std::size_t r = 0; r < lp.rows.size(); ++r) {
      gl[lp.first_row + r] = lp.rows[r].lower;
      gu[lp.first_row + r] = lp.rows[r].upper;
    }
  gl.back() = gu.back() = setup_.t_final;
}

namespace {
// y = (P0 + H P1) z and dy/dH = P1 z for the local variables of a cost point.
template <typename Vars>
void local_values(const Vars& vars, const double* x, Eigen::VectorXd& z) {
  z.resize(static_cast<int>(vars.size()));
  for (int i = 0; i < z.size(); ++i) z(i) = x[vars[i]];
}
}  // namespace

double FixedOrderTranscription::objective(const double* x) const {
  double total = 0.0;
  Eigen::VectorXd z;
  for (const auto& cp : cost_points_) {
    const double H = segment_length(x, cp.phase);
    local_values(cp.vars, x, z);
    const JointPoint y = (cp.P0 + H * cp.P1) * z;
    const Vec2 tau = robot_.inverse_dynamics({y(0), y(1)}, {y(2), y(3)}, {y(4), y(5)});
    total += cp.weight * H * (tau[0] * tau[0] + tau[1] * tau[1]);
  }
  return total;
}

void FixedOrderTranscription::objective_gradient(const double* x, double* gradient) const {
  std::fill(gradient, gradient + num_variables_, 0.0);
  Eigen::VectorXd z;
  for (const auto& cp : cost_points_) {
    const int S = segments_[cp.phase];
    const double H = segment_length(x, cp.phase);
    local_values(cp.vars, x, z);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> P = cp.P0 + H * cp.P1;
    const EffortDerivatives e = torque_effort(robot_, P * z, false);
    const Eigen::VectorXd gz = cp.weight * H * (P.transpose() * e.gradient);
    for (int i = 0; i < z.size(); ++i) gradient[cp.vars[i]] += gz(i);
    const double dy_dH_dot_grad = e.gradient.dot(cp.P1 * z);
    gradient[duration_index(cp.phase)] += cp.weight / S * (e.value + H * dy_dH_dot_grad);
  }
}

void FixedOrderTranscription::constraints(const double* x, double* g) const {
  int row = 0;
  for (const auto& d : defects_) {
    const double H = segment_length(x, d.phase);
    double v = 0.0;
    for (const auto& t : d.terms) v += (t.c0 + H * (t.c1 + H * t.c2)) * x[t.var];
    g[row++] = v;
  }
  for (const auto& pc : point_constraints_) {
    const Vec2 p = robot_.forward_kinematics({x[state_index(pc.node, 0)], x[state_index(pc.node, 1)]});
    g[row++] = p[0] - pc.target[0];
    g[row++] = p[1] - pc.target[1];
  }
  Eigen::VectorXd z;
  for (const auto& lp : limit_points_) {
    const double H = segment_length(x, lp.phase);
    local_values(lp.vars, x, z);
    const JointPoint y = (lp.P0 + H * lp.P1) * z;
    Vec2 tau{0.0, 0.0};
    if (lp.rows.front().kind == LimitKind::Torque) tau = robot_.inverse_dynamics({y(0), y(1)}, {y(2), y(3)}, {y(4), y(5)});
    for (const auto& r : lp.rows)
      g[row++] = r.kind == LimitKind::Torque ? tau[r.joint] : y(r.kind == LimitKind::Speed ? 2 + r.joint : r.joint);
  }
  double sum = 0.0;
  for (int p = 0; p < num_phases_; ++p) sum += x[duration_index(p)];
  g[row] = sum;
}

void FixedOrderTranscription::jacobian_values(const double* x, double* values) const {
  int k = 0;
  for (const auto& d : defects_) {
    const int S = segments_[d.phase];
    const double H = segment_length(x, d.phase);
    double dh = 0.0;
    for (const auto& t : d.terms) dh += (t.c1 + 2.0 * H * t.c2) * x[t.var];
    values[k++] = dh / S;
    for (const auto& t : d.terms) values[k++] = t.c0 + H * (t.c1 + H * t.c2);
  }
  for (const auto& pc : point_constraints_) {
    const auto J = robot_.jacobian({x[state_index(pc.node, 0)], x[state_index(pc.node, 1)]});
    for (int i = 0; i < 4; ++i) values[k++] = J[i];
  }
  Eigen::VectorXd z;
  for (const auto& lp : limit_points_) {
    const int S = segments_[lp.phase];
    const double H = segment_length(x, lp.phase);
    local_values(lp.vars, x, z);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> P = lp.P0 + H * lp.P1;
    const JointPoint dy_dH = lp.P1 * z;
    const bool torque = lp.rows.front().kind == LimitKind::Torque;
    const TorqueDerivatives t = torque ? joint_torques(robot_, P * z, false) : TorqueDerivatives{};
    for (const auto& r : lp.rows) {
      if (r.kind == LimitKind::Torque) {
        const JointGradient& gf = t.gradient[r.joint];
        values[k++] = gf.dot(dy_dH) / S;
        for (int i : r.locals) values[k++] = gf.dot(P.col(i));
      } else {
        const int c = r.kind == LimitKind::Speed ? 2 + r.joint : r.joint;
        values[k++] = dy_dH(c) / S;
        for (int i : r.locals) values[k++] = P(c, i);
      }
    }
  }
  for (int p = 0; p < num_phases_; ++p) values[k++] = 1.0;
}

void FixedOrderTranscription::hessian_values(const double* x, double objective_factor, const double* lambda,
                                             double* values) const {
  std::fill(values, values + hessian_pattern_.nonzeros(), 0.0);
  const double l1 = setup_.robot.l1, l2 = setup_.robot.l2;

  int row = 0;
  for (const auto& d : defects_) {
    const int S = segments_[d.phase];
    const double H = segment_length(x, d.phase);
    const double mult = lambda[row++];
    double hh = 0.0;
    for (std::size_t i = 0; i < d.terms.size(); ++i) {
      const auto& t = d.terms[i];
      if (d.hessian_hz[i] >= 0) values[d.hessian_hz[i]] += mult * (t.c1 + 2.0 * H * t.c2) / S;
      hh += 2.0 * t.c2 * x[t.var];
    }
    if (d.hessian_hh >= 0) values[d.hessian_hh] += mult * hh / (S * S);
  }
  for (const auto& pc : point_constraints_) {
    const double q1 = x[state_index(pc.node, 0)], q2 = x[state_index(pc.node, 1)];
    const double lx = lambda[row++], ly = lambda[row++];
    // Second derivatives of x = l1 cos q1 + l2 cos q12 and y = l1 sin q1 + l2 sin q12.
    const double c1 = std::cos(q1), s1 = std::sin(q1), c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
    const double xx11 = -l1 * c1 - l2 * c12, xx12 = -l2 * c12;
    const double yy11 = -l1 * s1 - l2 * s12, yy12 = -l2 * s12;
    values[pc.hessian[0]] += lx * xx11 + ly * yy11;
    values[pc.hessian[1]] += lx * xx12 + ly * yy12;
    values[pc.hessian[2]] += lx * xx12 + ly * yy12;
  }
  Eigen::VectorXd z;
  for (const auto& lp : limit_points_) {
    const int S = segments_[lp.phase];
    const int n = static_cast<int>(lp.vars.size());
    const double H = segment_length(x, lp.phase);
    bool any = false;
    for (std::size_t r = 0; r < lp.rows.size(); ++r) any = any || lambda[lp.first_row + r] != 0.0;
    if (!any) continue;
    local_values(lp.vars, x, z);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> P = lp.P0 + H * lp.P1;
    const bool torque = lp.rows.front().kind == LimitKind::Torque;
    // f(y) with y bilinear in (h, z): Jy^T Hf Jy, plus grad f . P1 / S on (h, z) both ways.
    Eigen::Matrix<double, 6, Eigen::Dynamic> Jy(6, n + 1);
    Jy.col(0) = lp.P1 * z / S;
    Jy.rightCols(n) = P;
    const TorqueDerivatives t = torque ? joint_torques(robot_, P * z) : TorqueDerivatives{};
    for (std::size_t r = 0; r < lp.rows.size(); ++r) {
      const double mult = lambda[lp.first_row + r];
      if (mult == 0.0) continue;
      const LimitRow& row_info = lp.rows[r];
      if (row_info.kind == LimitKind::Torque) {
        const JointGradient& gf = t.gradient[row_info.joint];
        Eigen::MatrixXd local = Jy.transpose() * t.hessian[row_info.joint] * Jy;
        const Eigen::RowVectorXd cross = gf.transpose() * lp.P1 / S;
        local.block(0, 1, 1, n) += cross;
        local.block(1, 0, n, 1) += cross.transpose();
        for (int a = 0; a <= n; ++a)
          for (int b = 0; b <= a; ++b) values[lp.hessian_index(a, b)] += mult * local(a, b);
      } else {
        const int c = row_info.kind == LimitKind::Speed ? 2 + row_info.joint : row_info.joint;
        for (int i = 0; i < n; ++i)
          if (lp.P1(c, i) != 0.0) values[lp.hessian_index(0, 1 + i)] += mult * lp.P1(c, i) / S;
      }
    }
  }
  if (objective_factor == 0.0) return;

  for (const auto& cp : cost_points_) {
    const int S = segments_[cp.phase];
    const double H = segment_length(x, cp.phase);
    local_values(cp.vars, x, z);
    const int n = static_cast<int>(z.size());
    const Eigen::Matrix<double, 6, Eigen::Dynamic> P = cp.P0 + H * cp.P1;
    const EffortDerivatives e = torque_effort(robot_, P * z);
    // Jacobian of y with respect to the local variables (h, z).
    Eigen::Matrix<double, 6, Eigen::Dynamic> Jy(6, n + 1);
    Jy.col(0) = cp.P1 * z / S;
    Jy.rightCols(n) = P;
    const Eigen::VectorXd gamma = Jy.transpose() * e.gradient;
    Eigen::MatrixXd local = H * (Jy.transpose() * e.hessian * Jy);
    // y is bilinear in (h, z): d2y/dh dz_m = P1(:, m) / S.
    const Eigen::RowVectorXd cross = e.gradient.transpose() * cp.P1 / S;
    local.block(0, 1, 1, n) += H * cross;
    local.block(1, 0, n, 1) += H * cross.transpose();
    // d(H)/dh = 1/S times the gradient of phi, both ways.
    local.row(0) += gamma.transpose() / S;
    local.col(0) += gamma / S;
    const double f = objective_factor * cp.weight;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= a; ++b) values[cp.hessian_index(a, b)] += f * local(a, b);
  }
}

std::vector<double> FixedOrderTranscription::phase_durations(const double* x) const {
  std::vector<double> h(num_phases_);
  for (int p = 0; p < num_phases_; ++p) h[p] = x[duration_index(p)];
  return h;
}

std::vector<double> FixedOrderTranscription::passage_times(const double* x) const {
  std::vector<double> t;
  double sum = 0.0;
  for (int p = 0; p + 1 < num_phases_; ++p) {
    sum += x[duration_index(p)];
    t.push_back(sum);
  }
  return t;
}

std::vector<Elbow> FixedOrderTranscription::visit_elbows(const double* x) const {
  std::vector<Elbow> out;
  for (int p = 0; p + 1 < num_phases_; ++p)
    out.push_back(std::sin(x[state_index(first_node(p + 1), 1)]) >= 0.0 ? Elbow::Down : Elbow::Up);
  return out;
}

FixedOrderTranscription::InterpolantPoint FixedOrderTranscription::interpolate_segment(const double* x, int p, int s,
                                                                                       double tau) const {
  const double H = segment_length(x, p);
  const int node0 = first_node(p) + 2 * s;
  InterpolantPoint out;
  for (int j = 0; j < 2; ++j) {
    std::array<double, 3> pos, vel, vel_slope, acc_slope;
    for (int i = 0; i < 3; ++i) {
      pos[i] = x[state_index(node0 + i, j)];
      vel[i] = x[state_index(node0 + i, 2 + j)];
      vel_slope[i] = 0.5 * H * vel[i];
      acc_slope[i] = 0.5 * H * x[control_index(p, 4 * s + 2 * i, j)];
    }
    const auto q = gl5::hermite_quintic(pos, vel_slope, tau);
    const auto v = gl5::hermite_quintic(vel, acc_slope, tau);
    out.q[j] = q.value;
    out.q_rate[j] = q.slope * 2.0 / H;
    out.qd[j] = v.value;
    out.qdd[j] = v.slope * 2.0 / H;
  }
  return out;
}

FixedOrderTranscription::InterpolantPoint FixedOrderTranscription::interpolate(const double* x, int p,
                                                                               double local_time) const {
  const int S = segments_[p];
  const double H = segment_length(x, p);
  const int s = std::clamp(static_cast<int>(local_time / H), 0, S - 1);
  const double tau = std::clamp(2.0 * (local_time - s * H) / H - 1.0, -1.0, 1.0);
  return interpolate_segment(x, p, s, tau);
}

SampledTrajectory FixedOrderTranscription::sample(const double* x, int samples) const {
  SampledTrajectory tr;
  const std::vector<double> h = phase_durations(x);
  double total = 0.0;
  for (double v : h) total += v;
  for (int i = 0; i < samples; ++i) {
    const double t = setup_.t_final * i / (samples - 1);
    // The phase holding t (a boundary belongs to the later phase), on the solution's
    // own time axis, which ends at sum h = t_final up to the constraint tolerance.
    const double t_scaled = t * total / setup_.t_final;
    int p = 0;
    double begin = 0.0;
    while (p + 1 < num_phases_ && t_scaled >= begin + h[p]) begin += h[p++];
    const InterpolantPoint point = interpolate(x, p, t_scaled - begin);
    const Vec2 tau = torque(point);
    tr.t.push_back(t);
    tr.q1.push_back(point.q[0]);
    tr.q2.push_back(point.q[1]);
    tr.dq1.push_back(point.qd[0]);
    tr.dq2.push_back(point.qd[1]);
    tr.tau1.push_back(tau[0]);
    tr.tau2.push_back(tau[1]);
  }
  return tr;
}

}  // namespace multigoal

namespace multigoal {

namespace {
// Minimum-jerk time scaling on [0, 1]: zero speed and acceleration at both ends.
double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}
double inverse_min_jerk(double s) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (min_jerk(mid) < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

// The initial guess: the joint angles of every visit by inverse kinematics on the
// start's elbow branch (q1 unwrapped along the order), passage times from one
// minimum-jerk profile over the workspace path length, and through them the clamped
// cubic spline in joint space, which starts and ends at rest and gives consistent
// velocities and accelerations. A smooth guess matters: a polyline's corners cost
// Ipopt dozens of iterations.
void FixedOrderTranscription::build_initial_guess() {
  const double T = setup_.t_final;
  std::vector<Vec2> path = {robot_.forward_kinematics(setup_.start_q)};
  path.insert(path.end(), setup_.visit_points.begin(), setup_.visit_points.end());
  path.push_back(setup_.goal);

  std::vector<double> length = {0.0};
  for (std::size_t i = 1; i < path.size(); ++i)
    length.push_back(length.back() + std::hypot(path[i][0] - path[i - 1][0], path[i][1] - path[i - 1][1]));
  const double total_length = std::max(length.back(), 1e-12);

  // Phase durations from the profile, kept above the minimum with the excess taken
  // proportionally from the longer phases.
  std::vector<double> h(num_phases_);
  for (int p = 0; p < num_phases_; ++p)
    h[p] = T * (inverse_min_jerk(length[p + 1] / total_length) - inverse_min_jerk(length[p] / total_length));
  if (static_cast<int>(setup_.initial_durations.size()) == num_phases_) {
    double sum = 0.0;
    bool positive = true;
    for (double v : setup_.initial_durations) {
      sum += v;
      positive = positive && std::isfinite(v) && v > 0.0;
    }
    if (positive && std::abs(sum - T) <= 1e-9 * T) h = setup_.initial_durations;
  }
  const double floor = std::min(1.5 * setup_.min_phase_duration, 0.5 * (setup_.min_phase_duration + T / num_phases_));
  for (int pass = 0; pass < 50; ++pass) {
    double deficit = 0.0, spare = 0.0;
    for (double v : h) (v < floor ? deficit : spare) += v < floor ? floor - v : v - floor;
    if (deficit <= 1e-15) break;
    for (double& v : h) v = v < floor ? floor : v - deficit * (v - floor) / spare;
  }
  std::vector<double> knots = {0.0};
  for (double v : h) knots.push_back(knots.back() + v);

  std::vector<double> q1 = {setup_.start_q[0]}, q2 = {setup_.start_q[1]};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const bool visit = i < path.size() - 1;
    const Elbow elbow = visit && i <= setup_.visit_elbows.size() ? setup_.visit_elbows[i - 1] : setup_.elbow;
    // Every visit and the goal are reachable within the limits (validated).
    const Vec2 q = robot_.next_configuration(path[i], elbow, {q1.back(), q2.back()}).value_or(Vec2{q1.back(), q2.back()});
    q1.push_back(q[0]);
    q2.push_back(q[1]);
  }
  const ClampedCubicSpline spline[2] = {ClampedCubicSpline(knots, q1), ClampedCubicSpline(knots, q2)};

  initial_guess_.assign(num_variables_, 0.0);
  for (int p = 0; p < num_phases_; ++p) {
    initial_guess_[duration_index(p)] = h[p];
    const int S = segments_[p];
    const double H = h[p] / S;
    for (int point = 0; point <= 4 * S; ++point) {
      const int s = std::min(point / 4, S - 1);
      const double tau = gl5::kPointTau[point - 4 * s];
      // Clamp into the phase so that a point on a knot takes this phase's side.
      const double t = std::clamp(knots[p] + H * (s + 0.5 * (tau + 1.0)), knots[p], knots[p + 1]);
      for (int j = 0; j < 2; ++j) {
        const auto sample = spline[j](t);
        initial_guess_[control_index(p, point, j)] = sample.curvature;
        if (point % 2 == 0) {
          const int node = first_node(p) + point / 2;
          initial_guess_[state_index(node, j)] = sample.value;
          initial_guess_[state_index(node, 2 + j)] = sample.slope;
        }
      }
    }
  }
  for (int j = 0; j < 2; ++j) {
    initial_guess_[state_index(num_nodes_ - 1, 2 + j)] = 0.0;
  }
}

}  // namespace multigoal
