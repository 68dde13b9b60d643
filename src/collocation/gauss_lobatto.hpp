#pragma once
// Coefficients of fifth-degree Gauss-Lobatto collocation (Herman & Conway 1996), as
// fixed in docs/formulation.md, section 3. On a segment of length h with local time
// tau in [-1, 1] the state is known at tau = -1, 0, +1 ("k", "c", "k1"); the quintic
// Hermite interpolant through those values and slopes is evaluated at the two
// collocation points tau = -/+ sqrt(3/7), where the defects are imposed.

#include <array>
#include <cmath>

namespace multigoal::gl5 {

inline const double kSqrt21 = std::sqrt(21.0);
inline const double kCollocationTau = std::sqrt(3.0 / 7.0);

// The five points of a segment in local time, in the order used everywhere:
// k, c1, c, c2, k1.
inline const std::array<double, 5> kPointTau = {-1.0, -kCollocationTau, 0.0, kCollocationTau, 1.0};
// Lobatto quadrature weights on those points for a segment of unit length (sum 1,
// exact to degree 7): the integral over a segment of length h is h * sum w_i g_i.
inline const std::array<double, 5> kQuadratureWeight = {1.0 / 20.0, 49.0 / 180.0, 16.0 / 45.0,
                                                        49.0 / 180.0, 1.0 / 20.0};

// x_ci = A[i] . (x_k, x_c, x_k1) + h B[i] . (f_k, f_c, f_k1), i = 0 (c1), 1 (c2).
struct InterpolationRow {
  std::array<double, 3> A, B;
};
inline const std::array<InterpolationRow, 2> kInterpolation = {{
    {{(231.0 + 39.0 * kSqrt21) / 686.0, 224.0 / 686.0, (231.0 - 39.0 * kSqrt21) / 686.0},
     {(21.0 + 3.0 * kSqrt21) / 686.0, -16.0 * kSqrt21 / 686.0, (3.0 * kSqrt21 - 21.0) / 686.0}},
    {{(231.0 - 39.0 * kSqrt21) / 686.0, 224.0 / 686.0, (231.0 + 39.0 * kSqrt21) / 686.0},
     {(21.0 - 3.0 * kSqrt21) / 686.0, 16.0 * kSqrt21 / 686.0, -(21.0 + 3.0 * kSqrt21) / 686.0}},
}};

// D_i = C[i] . (x_k, x_c, x_k1) + h ( E[i] . (f_k, f_c, f_k1) + Ec f(x_ci, u_ci) ).
struct DefectRow {
  std::array<double, 3> C, E;
};
inline const std::array<DefectRow, 2> kDefect = {{
    {{(180.0 + 32.0 * kSqrt21) / 360.0, -64.0 * kSqrt21 / 360.0, (32.0 * kSqrt21 - 180.0) / 360.0},
     {(9.0 + kSqrt21) / 360.0, 64.0 / 360.0, (9.0 - kSqrt21) / 360.0}},
    {{(180.0 - 32.0 * kSqrt21) / 360.0, 64.0 * kSqrt21 / 360.0, -(180.0 + 32.0 * kSqrt21) / 360.0},
     {(9.0 - kSqrt21) / 360.0, 64.0 / 360.0, (9.0 + kSqrt21) / 360.0}},
}};
inline const double kDefectCollocationWeight = 98.0 / 360.0;

// The quintic Hermite interpolant on [-1, 1] through values y and local-time slopes
// dy/dtau at tau = -1, 0, 1: value and dy/dtau at tau.
struct HermiteValue {
  double value, slope;
};
HermiteValue hermite_quintic(const std::array<double, 3>& y, const std::array<double, 3>& dy_dtau,
                             double tau);

}  // namespace multigoal::gl5
