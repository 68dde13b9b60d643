#include "robot_model.hpp"

#include <cmath>

namespace multigoal {

const char* to_string(Elbow elbow) { return elbow == Elbow::Down ? "down" : "up"; }

RobotModel::RobotModel(const RobotParams& p) : params_(p) {
  k_.a = p.I1 + p.I2 + p.m1 * p.r1 * p.r1 + p.m2 * (p.l1 * p.l1 + p.r2 * p.r2);
  k_.b = p.m2 * p.l1 * p.r2;
  k_.d = p.I2 + p.m2 * p.r2 * p.r2;
}

Vec2 RobotModel::inverse_dynamics(const Vec2& q, const Vec2& qd, const Vec2& qdd) const {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double m11 = k_.a + 2.0 * k_.b * c2, m12 = k_.d + k_.b * c2, m22 = k_.d;
  const double h1 = -k_.b * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
  const double h2 = k_.b * s2 * qd[0] * qd[0];
  return {m11 * qdd[0] + m12 * qdd[1] + h1, m12 * qdd[0] + m22 * qdd[1] + h2};
}

Vec2 RobotModel::forward_dynamics(const Vec2& q, const Vec2& qd, const Vec2& tau) const {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double m11 = k_.a + 2.0 * k_.b * c2, m12 = k_.d + k_.b * c2, m22 = k_.d;
  const double h1 = -k_.b * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
  const double h2 = k_.b * s2 * qd[0] * qd[0];
  const double r1 = tau[0] - h1, r2 = tau[1] - h2;
  const double det = m11 * m22 - m12 * m12;  // > 0: M is positive definite
  return {(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det};
}

double RobotModel::kinetic_energy(const Vec2& q, const Vec2& qd) const {
  const double c2 = std::cos(q[1]);
  const double m11 = k_.a + 2.0 * k_.b * c2, m12 = k_.d + k_.b * c2, m22 = k_.d;
  return 0.5 * (m11 * qd[0] * qd[0] + 2.0 * m12 * qd[0] * qd[1] + m22 * qd[1] * qd[1]);
}

Vec2 RobotModel::forward_kinematics(const Vec2& q) const {
  return {params_.l1 * std::cos(q[0]) + params_.l2 * std::cos(q[0] + q[1]),
          params_.l1 * std::sin(q[0]) + params_.l2 * std::sin(q[0] + q[1])};
}

std::array<double, 4> RobotModel::jacobian(const Vec2& q) const {
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s12 = std::sin(q[0] + q[1]), c12 = std::cos(q[0] + q[1]);
  return {-params_.l1 * s1 - params_.l2 * s12, -params_.l2 * s12,
          params_.l1 * c1 + params_.l2 * c12, params_.l2 * c12};
}

double RobotModel::min_reach() const { return std::abs(params_.l1 - params_.l2); }
double RobotModel::max_reach() const { return params_.l1 + params_.l2; }

bool RobotModel::reachable(const Vec2& p) const {
  const double r = std::hypot(p[0], p[1]);
  // A relative slack of 1e-12 keeps points computed by FK on the boundary reachable.
  const double slack = 1e-12 * max_reach();
  return std::isfinite(r) && r >= min_reach() - slack && r <= max_reach() + slack;
}

std::optional<Vec2> RobotModel::inverse_kinematics(const Vec2& p, Elbow elbow) const {
  if (!reachable(p)) return std::nullopt;
  const double l1 = params_.l1, l2 = params_.l2;
  double c2 = (p[0] * p[0] + p[1] * p[1] - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  c2 = std::fmax(-1.0, std::fmin(1.0, c2));
  double q2 = std::acos(c2);
  if (elbow == Elbow::Up) q2 = -q2;
  const double q1 = std::atan2(p[1], p[0]) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  return Vec2{std::remainder(q1, 2.0 * M_PI), q2};
}

}  // namespace multigoal
