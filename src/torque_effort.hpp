#pragma once
// The integrand of the energy, phi = tau1^2 + tau2^2 with tau = M(q) qdd + c(q, qd),
// as a function of y = (q2, qd1, qd2, qdd1, qdd2) (it does not depend on q1), with its
// exact gradient and Hessian. The transcription uses qdd as the control.

#include <Eigen/Core>

#include "robot_model.hpp"

namespace multigoal {

using EffortPoint = Eigen::Matrix<double, 5, 1>;

struct EffortDerivatives {
  double value;
  Eigen::Matrix<double, 5, 1> gradient;
  Eigen::Matrix<double, 5, 5> hessian;
};

EffortDerivatives torque_effort(const InertiaConstants& k, const EffortPoint& y);

}  // namespace multigoal
