#pragma once
// The cubic spline through (t_i, y_i) with zero slope at both ends: among all C2
// interpolants with those end slopes it has the least integral of y''^2, which makes
// it a cheap, smooth stand-in for a rest-to-rest motion through given joint angles.

#include <vector>

namespace multigoal {

class ClampedCubicSpline {
 public:
  // knots strictly increasing, at least two; values one per knot.
  ClampedCubicSpline(std::vector<double> knots, std::vector<double> values);

  struct Sample {
    double value, slope, curvature;  // y, y', y''
  };
  Sample operator()(double t) const;  // clamped to the knot range

 private:
  std::vector<double> t_, y_, m_;  // m: second derivatives at the knots
};

}  // namespace multigoal
