#pragma once
// The bound of a node nothing bounds yet, and the energy of an order with no solution.

#include <limits>

namespace multigoal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace multigoal
