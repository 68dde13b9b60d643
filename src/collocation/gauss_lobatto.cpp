#include "collocation/gauss_lobatto.hpp"

#include <Eigen/Dense>

namespace multigoal::gl5 {

namespace {
// Maps (y(-1), y(0), y(1), y'(-1), y'(0), y'(1)) to the monomial coefficients c0..c5.
Eigen::Matrix<double, 6, 6> hermite_to_monomial() {
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  const double nodes[3] = {-1.0, 0.0, 1.0};
  for (int i = 0; i < 3; ++i) {
    for (int p = 0; p < 6; ++p) {
      m(i, p) = std::pow(nodes[i], p);
      m(3 + i, p) = p == 0 ? 0.0 : p * std::pow(nodes[i], p - 1);
    }
  }
  return m.inverse();
}
}  // namespace

HermiteValue hermite_quintic(const std::array<double, 3>& y, const std::array<double, 3>& dy_dtau,
                             double tau) {
  static const Eigen::Matrix<double, 6, 6> kToMonomial = hermite_to_monomial();
  Eigen::Matrix<double, 6, 1> data;
  data << y[0], y[1], y[2], dy_dtau[0], dy_dtau[1], dy_dtau[2];
  const Eigen::Matrix<double, 6, 1> c = kToMonomial * data;
  double value = 0.0, slope = 0.0;
  for (int p = 5; p >= 0; --p) {
    slope = slope * tau + value;
    value = value * tau + c(p);
  }
  return {value, slope};
}

}  // namespace multigoal::gl5
