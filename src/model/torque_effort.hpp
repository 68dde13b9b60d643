#pragma once
// The joint torques tau = M(q) qdd + c(q, qd) + G(q) + F(qd) (docs/formulation.md, section 1 and
// 1b) and the integrand of the energy, phi = tau1^2 + tau2^2, as functions of the joint
// point y = (q1, q2, qd1, qd2, qdd1, qdd2), with exact gradients and Hessians. The
// transcription uses qdd as the control, so these are what its cost and its torque-limit
// rows differentiate. Without gravity nothing depends on q1 (its entries are zero).

#include <array>

#include <Eigen/Core>

#include "model/robot_model.hpp"

namespace multigoal {

using JointPoint = Eigen::Matrix<double, 6, 1>;
using JointGradient = Eigen::Matrix<double, 6, 1>;
using JointHessian = Eigen::Matrix<double, 6, 6>;

struct TorqueDerivatives {
  Vec2 tau;
  std::array<JointGradient, 2> gradient;  // of tau1, tau2
  std::array<JointHessian, 2> hessian;    // left unset when not asked for
};

// The Hessians only when `with_hessian`: gradients alone are most of the calls (the cost's
// gradient, the surrogate), and the Hessians cost more than the rest.
TorqueDerivatives joint_torques(const RobotModel& model, const JointPoint& y, bool with_hessian = true);

struct EffortDerivatives {
  double value;
  JointGradient gradient;
  JointHessian hessian;
};

EffortDerivatives torque_effort(const TorqueDerivatives& torques, bool with_hessian = true);
EffortDerivatives torque_effort(const RobotModel& model, const JointPoint& y, bool with_hessian = true);

}  // namespace multigoal
