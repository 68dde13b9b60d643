#pragma once
// Numbers in messages and labels: the shortest of fixed or scientific notation with
// `significant` significant digits, trailing zeros dropped (printf's %g). One rule, so
// that an option's value reads the same in every error message.

#include <string>

namespace multigoal {

std::string format_number(double x, int significant = 6);

}  // namespace multigoal
