#include "model/robot_model.hpp"

#include <cmath>

namespace multigoal {

const char* to_string(Elbow elbow) { return elbow == Elbow::Down ? "down" : "up"; }

bool JointLimits::has_torque() const { return std::isfinite(torque[0]) || std::isfinite(torque[1]); }
bool JointLimits::has_speed() const { return std::isfinite(speed[0]) || std::isfinite(speed[1]); }
bool JointLimits::has_position() const {
  return std::isfinite(position_lower[0]) || std::isfinite(position_lower[1]) || std::isfinite(position_upper[0]) ||
         std::isfinite(position_upper[1]);
}
bool JointLimits::within_position(const Vec2& q) const {
  for (int j = 0; j < 2; ++j)
    if (!(q[j] >= position_lower[j] && q[j] <= position_upper[j])) return false;
  return true;
}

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
  const Vec2 g = gravity_torque(q), f = friction_torque(qd);
  return {m11 * qdd[0] + m12 * qdd[1] + h1 + g[0] + f[0], m12 * qdd[0] + m22 * qdd[1] + h2 + g[1] + f[1]};
}

Vec2 RobotModel::gravity_torque(const Vec2& q) const {
  if (params_.gravity == 0.0) return {0.0, 0.0};
  const RobotParams& p = params_;
  const double c12 = std::cos(q[0] + q[1]);
  return {p.gravity * ((p.m1 * p.r1 + p.m2 * p.l1) * std::cos(q[0]) + p.m2 * p.r2 * c12), p.gravity * p.m2 * p.r2 * c12};
}

Vec2 RobotModel::friction_torque(const Vec2& qd) const {
  const Friction& f = params_.friction;
  Vec2 out{0.0, 0.0};
  for (int j = 0; j < 2; ++j) {
    if (f.viscous[j] != 0.0) out[j] += f.viscous[j] * qd[j];
    if (f.coulomb[j] != 0.0) out[j] += f.coulomb[j] * std::tanh(qd[j] / f.coulomb_smoothing);
  }
  return out;
}

Vec2 RobotModel::forward_dynamics(const Vec2& q, const Vec2& qd, const Vec2& tau) const {
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double m11 = k_.a + 2.0 * k_.b * c2, m12 = k_.d + k_.b * c2, m22 = k_.d;
  const double h1 = -k_.b * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]);
  const double h2 = k_.b * s2 * qd[0] * qd[0];
  const Vec2 g = gravity_torque(q), f = friction_torque(qd);
  const double r1 = tau[0] - h1 - g[0] - f[0], r2 = tau[1] - h2 - g[1] - f[1];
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

std::vector<RobotModel::Configuration> RobotModel::configurations_within_limits(const Vec2& p) const {
  std::vector<Configuration> out;
  const JointLimits& lim = params_.limits;
  for (Elbow elbow : {Elbow::Down, Elbow::Up}) {
    const auto q = inverse_kinematics(p, elbow);
    if (!q) continue;
    // At full stretch or full fold both branches give the same angles: keep one.
    if (elbow == Elbow::Up && (*q)[1] == 0.0) continue;
    // Candidate angles of each joint: the IK angle shifted by whole turns into the range
    // (just the IK angle when the range is unbounded).
    std::vector<double> angles[2];
    for (int j = 0; j < 2; ++j) {
      if (!std::isfinite(lim.position_lower[j]) || !std::isfinite(lim.position_upper[j])) {
        // Half-open: the shift closest to the IK angle that is inside.
        double a = (*q)[j];
        if (a < lim.position_lower[j]) a += 2.0 * M_PI * std::ceil((lim.position_lower[j] - a) / (2.0 * M_PI));
        if (a > lim.position_upper[j]) a -= 2.0 * M_PI * std::ceil((a - lim.position_upper[j]) / (2.0 * M_PI));
        if (a >= lim.position_lower[j] && a <= lim.position_upper[j]) angles[j].push_back(a);
        continue;
      }
      const double first = std::ceil((lim.position_lower[j] - (*q)[j]) / (2.0 * M_PI));
      for (double k = first; (*q)[j] + 2.0 * M_PI * k <= lim.position_upper[j]; k += 1.0)
        angles[j].push_back((*q)[j] + 2.0 * M_PI * k);
    }
    for (double a1 : angles[0])
      for (double a2 : angles[1]) out.push_back({{a1, a2}, elbow});
  }
  return out;
}

std::optional<Vec2> RobotModel::next_configuration(const Vec2& p, Elbow preferred, const Vec2& previous) const {
  if (!params_.limits.has_position()) {
    const auto q = inverse_kinematics(p, preferred);
    if (!q) return std::nullopt;
    return Vec2{previous[0] + std::remainder((*q)[0] - previous[0], 2.0 * M_PI), (*q)[1]};
  }
  std::optional<Vec2> best;
  double best_distance = 0.0;
  for (const auto& c : configurations_within_limits(p)) {
    // Any configuration on the preferred branch before any on the other.
    const double distance =
        std::abs(c.q[0] - previous[0]) + std::abs(c.q[1] - previous[1]) + (c.elbow == preferred ? 0.0 : 1e6);
    if (!best || distance < best_distance) {
      best = c.q;
      best_distance = distance;
    }
  }
  return best;
}

}  // namespace multigoal
