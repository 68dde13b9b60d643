#pragma once
// The planar RR arm of docs/formulation.md, sections 1 and 1b: dynamics (gravity and joint
// friction included when the parameters have them), kinematics, inverse kinematics, and
// the joint limits a motion must respect. Pure functions of the parameters; no I/O, no
// solver.

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace multigoal {

using Vec2 = std::array<double, 2>;

inline double distance(const Vec2& a, const Vec2& b) { return std::hypot(b[0] - a[0], b[1] - a[1]); }

constexpr double kNoLimit = std::numeric_limits<double>::infinity();

// Bounds a motion must keep at every instant. An absent limit is infinite (the default):
// an instance without limits means what it meant before they existed.
struct JointLimits {
  Vec2 torque{kNoLimit, kNoLimit};  // |tau_i| <= torque[i] [N m]
  Vec2 speed{kNoLimit, kNoLimit};   // |qd_i| <= speed[i] [rad/s]
  // lower[i] <= q_i <= upper[i] [rad], absolute angles (no wrapping)
  Vec2 position_lower{-kNoLimit, -kNoLimit};
  Vec2 position_upper{kNoLimit, kNoLimit};

  bool has_torque() const;
  bool has_speed() const;
  bool has_position() const;
  bool any() const { return has_torque() || has_speed() || has_position(); }
  bool within_position(const Vec2& q) const;
};

// Joint friction: F_i(qd_i) = viscous[i] qd_i + coulomb[i] tanh(qd_i / coulomb_smoothing).
// The tanh keeps the problem smooth; as coulomb_smoothing -> 0 it tends to sign(qd_i).
struct Friction {
  Vec2 viscous{0.0, 0.0};    // [N m s/rad]
  Vec2 coulomb{0.0, 0.0};    // [N m]
  double coulomb_smoothing = 0.01;  // [rad/s]

  bool any() const { return viscous[0] != 0 || viscous[1] != 0 || coulomb[0] != 0 || coulomb[1] != 0; }
};

struct RobotParams {
  double l1 = 1.0, l2 = 1.0;            // link lengths [m]
  double m1 = 1.0, m2 = 1.0;            // link masses [kg]
  double r1 = 0.5, r2 = 0.5;            // joint-to-centre-of-mass distances [m]
  double I1 = 1.0 / 12.0, I2 = 1.0 / 12.0;  // inertias about the centre of mass [kg m^2]
  double gravity = 0.0;                 // [m/s^2] along -y; 0: the horizontal arm
  Friction friction;
  JointLimits limits;
};

enum class Elbow { Down, Up };  // Down: q2 = +acos(.) >= 0; Up: q2 = -acos(.) <= 0

const char* to_string(Elbow elbow);

// The three inertia constants a, b, d of M(q) (docs/formulation.md, section 1).
struct InertiaConstants {
  double a, b, d;
};

class RobotModel {
 public:
  explicit RobotModel(const RobotParams& params);

  const RobotParams& params() const { return params_; }
  const InertiaConstants& constants() const { return k_; }

  // tau = M(q) qdd + c(q, qd) + G(q) + F(qd)
  Vec2 inverse_dynamics(const Vec2& q, const Vec2& qd, const Vec2& qdd) const;
  // qdd = M(q)^-1 (tau - c(q, qd) - G(q) - F(qd))
  Vec2 forward_dynamics(const Vec2& q, const Vec2& qd, const Vec2& tau) const;
  // G(q): the torques that hold the arm still against gravity.
  Vec2 gravity_torque(const Vec2& q) const;
  // F(qd): the torques that friction takes.
  Vec2 friction_torque(const Vec2& qd) const;
  // 0.5 qd^T M(q) qd
  double kinetic_energy(const Vec2& q, const Vec2& qd) const;

  Vec2 forward_kinematics(const Vec2& q) const;
  // d(x, y)/d(q1, q2), row-major: {dx/dq1, dx/dq2, dy/dq1, dy/dq2}
  std::array<double, 4> jacobian(const Vec2& q) const;

  bool reachable(const Vec2& p) const;
  // Joint angles that put the end-effector at p on the given branch, or nothing when
  // p is out of reach. q1 is in (-pi, pi].
  std::optional<Vec2> inverse_kinematics(const Vec2& p, Elbow elbow) const;
  // Every configuration that puts the end-effector at p and lies within the position
  // limits: both branches, each angle shifted by whole turns into its range. Without
  // position limits, the two inverse_kinematics solutions. Empty when p is out of reach
  // or no configuration fits.
  struct Configuration {
    Vec2 q;
    Elbow elbow;
  };
  std::vector<Configuration> configurations_within_limits(const Vec2& p) const;
  // The configuration a path through p takes after `previous`: on the `preferred` branch,
  // q1 unwrapped to within pi of previous[0]. With position limits, among the
  // configurations within them the one nearest `previous` (sum of |dq_j|), on the
  // preferred branch when one fits there. Nothing when p is out of reach (within limits).
  std::optional<Vec2> next_configuration(const Vec2& p, Elbow preferred, const Vec2& previous) const;

  double min_reach() const;
  double max_reach() const;

 private:
  RobotParams params_;
  InertiaConstants k_;
};

}  // namespace multigoal
