#pragma once
// The gap of a tree search, one formula for bnb, its merge of parts and Bonmin.

#include <cmath>
#include <limits>

namespace multigoal {

// (incumbent - bound) / |incumbent|; +inf when either is not finite or the incumbent is 0,
// where no relative gap is defined.
inline double relative_gap(double incumbent, double bound) {
  if (!std::isfinite(incumbent) || !std::isfinite(bound) || incumbent == 0)
    return std::numeric_limits<double>::infinity();
  return (incumbent - bound) / std::abs(incumbent);
}

}  // namespace multigoal
