#include "torque_effort.hpp"

#include <cmath>

namespace multigoal {

EffortDerivatives torque_effort(const InertiaConstants& k, const EffortPoint& y) {
  const double q2 = y(0), v1 = y(1), v2 = y(2), a1 = y(3), a2 = y(4);
  const double c = std::cos(q2), s = std::sin(q2);
  const double w = 2.0 * v1 * v2 + v2 * v2;  // the velocity product in c1(q, qd)

  const double tau1 = (k.a + 2.0 * k.b * c) * a1 + (k.d + k.b * c) * a2 - k.b * s * w;
  const double tau2 = (k.d + k.b * c) * a1 + k.d * a2 + k.b * s * v1 * v1;

  Eigen::Matrix<double, 5, 1> g1, g2;  // gradients of tau1, tau2
  g1 << -2.0 * k.b * s * a1 - k.b * s * a2 - k.b * c * w, -2.0 * k.b * s * v2, -2.0 * k.b * s * (v1 + v2),
      k.a + 2.0 * k.b * c, k.d + k.b * c;
  g2 << -k.b * s * a1 + k.b * c * v1 * v1, 2.0 * k.b * s * v1, 0.0, k.d + k.b * c, k.d;

  Eigen::Matrix<double, 5, 5> h1 = Eigen::Matrix<double, 5, 5>::Zero();  // Hessian of tau1
  h1(0, 0) = -2.0 * k.b * c * a1 - k.b * c * a2 + k.b * s * w;
  h1(0, 1) = h1(1, 0) = -2.0 * k.b * c * v2;
  h1(0, 2) = h1(2, 0) = -2.0 * k.b * c * (v1 + v2);
  h1(0, 3) = h1(3, 0) = -2.0 * k.b * s;
  h1(0, 4) = h1(4, 0) = -k.b * s;
  h1(1, 2) = h1(2, 1) = -2.0 * k.b * s;
  h1(2, 2) = -2.0 * k.b * s;

  Eigen::Matrix<double, 5, 5> h2 = Eigen::Matrix<double, 5, 5>::Zero();  // Hessian of tau2
  h2(0, 0) = -k.b * c * a1 - k.b * s * v1 * v1;
  h2(0, 1) = h2(1, 0) = 2.0 * k.b * c * v1;
  h2(0, 3) = h2(3, 0) = -k.b * s;
  h2(1, 1) = 2.0 * k.b * s;

  EffortDerivatives out;
  out.value = tau1 * tau1 + tau2 * tau2;
  out.gradient = 2.0 * (tau1 * g1 + tau2 * g2);
  out.hessian = 2.0 * (g1 * g1.transpose() + g2 * g2.transpose() + tau1 * h1 + tau2 * h2);
  return out;
}

}  // namespace multigoal
