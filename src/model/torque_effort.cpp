#include "model/torque_effort.hpp"

#include <cmath>

namespace multigoal {

TorqueDerivatives joint_torques(const RobotModel& model, const JointPoint& y, bool with_hessian) {
  const InertiaConstants& k = model.constants();
  const RobotParams& p = model.params();
  const double q1 = y(0), q2 = y(1), v1 = y(2), v2 = y(3), a1 = y(4), a2 = y(5);
  const double c = std::cos(q2), s = std::sin(q2);
  const double w = 2.0 * v1 * v2 + v2 * v2;  // the velocity product in c1(q, qd)

  TorqueDerivatives out;
  double tau1 = (k.a + 2.0 * k.b * c) * a1 + (k.d + k.b * c) * a2 - k.b * s * w;
  double tau2 = (k.d + k.b * c) * a1 + k.d * a2 + k.b * s * v1 * v1;

  JointGradient& g1 = out.gradient[0];
  JointGradient& g2 = out.gradient[1];
  g1 << 0.0, -2.0 * k.b * s * a1 - k.b * s * a2 - k.b * c * w, -2.0 * k.b * s * v2, -2.0 * k.b * s * (v1 + v2),
      k.a + 2.0 * k.b * c, k.d + k.b * c;
  g2 << 0.0, -k.b * s * a1 + k.b * c * v1 * v1, 2.0 * k.b * s * v1, 0.0, k.d + k.b * c, k.d;

  JointHessian& h1 = out.hessian[0];
  JointHessian& h2 = out.hessian[1];
  if (with_hessian) {
    h1.setZero();
    h1(1, 1) = -2.0 * k.b * c * a1 - k.b * c * a2 + k.b * s * w;
    h1(1, 2) = h1(2, 1) = -2.0 * k.b * c * v2;
    h1(1, 3) = h1(3, 1) = -2.0 * k.b * c * (v1 + v2);
    h1(1, 4) = h1(4, 1) = -2.0 * k.b * s;
    h1(1, 5) = h1(5, 1) = -k.b * s;
    h1(2, 3) = h1(3, 2) = -2.0 * k.b * s;
    h1(3, 3) = -2.0 * k.b * s;
    h2.setZero();
    h2(1, 1) = -k.b * c * a1 - k.b * s * v1 * v1;
    h2(1, 2) = h2(2, 1) = 2.0 * k.b * c * v1;
    h2(1, 4) = h2(4, 1) = -k.b * s;
    h2(2, 2) = 2.0 * k.b * s;
  }
  if (p.gravity != 0.0) {
    // G1 = ga cos q1 + gb cos(q1 + q2), G2 = gb cos(q1 + q2)
    const double ga = p.gravity * (p.m1 * p.r1 + p.m2 * p.l1), gb = p.gravity * p.m2 * p.r2;
    const double c1 = std::cos(q1), s1 = std::sin(q1), c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);
    tau1 += ga * c1 + gb * c12;
    tau2 += gb * c12;
    g1(0) += -ga * s1 - gb * s12;
    g1(1) += -gb * s12;
    g2(0) += -gb * s12;
    g2(1) += -gb * s12;
    if (with_hessian) {
      h1(0, 0) += -ga * c1 - gb * c12;
      h1(0, 1) += -gb * c12;
      h1(1, 0) += -gb * c12;
      h1(1, 1) += -gb * c12;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) h2(i, j) += -gb * c12;
    }
  }
  const Friction& f = p.friction;
  double* tau[2] = {&tau1, &tau2};
  for (int j = 0; j < 2; ++j) {
    const double v = y(2 + j);
    if (f.viscous[j] != 0.0) {
      *tau[j] += f.viscous[j] * v;
      out.gradient[j](2 + j) += f.viscous[j];
    }
    if (f.coulomb[j] != 0.0) {
      const double eps = f.coulomb_smoothing, t = std::tanh(v / eps), sech2 = 1.0 - t * t;
      *tau[j] += f.coulomb[j] * t;
      out.gradient[j](2 + j) += f.coulomb[j] * sech2 / eps;
      if (with_hessian) out.hessian[j](2 + j, 2 + j) += -2.0 * f.coulomb[j] * t * sech2 / (eps * eps);
    }
  }
  out.tau = {tau1, tau2};
  return out;
}

EffortDerivatives torque_effort(const TorqueDerivatives& t, bool with_hessian) {
  EffortDerivatives out;
  out.value = t.tau[0] * t.tau[0] + t.tau[1] * t.tau[1];
  out.gradient = 2.0 * (t.tau[0] * t.gradient[0] + t.tau[1] * t.gradient[1]);
  if (!with_hessian) return out;
  out.hessian = 2.0 * (t.gradient[0] * t.gradient[0].transpose() + t.gradient[1] * t.gradient[1].transpose() +
                       t.tau[0] * t.hessian[0] + t.tau[1] * t.hessian[1]);
  return out;
}

EffortDerivatives torque_effort(const RobotModel& model, const JointPoint& y, bool with_hessian) {
  return torque_effort(joint_torques(model, y, with_hessian), with_hessian);
}

}  // namespace multigoal
