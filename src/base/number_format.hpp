#pragma once
// Numbers in messages and labels, one rule each so that a value reads the same wherever
// it is printed.

#include <string>

namespace multigoal {

// The shortest of fixed or scientific notation with `significant` significant digits,
// trailing zeros dropped (printf's %g): option values in error messages.
std::string format_number(double x, int significant = 6);

// `decimals` decimals (printf's %f), for values printed side by side in progress lines
// and summaries; "inf", "-inf" or "nan" when not finite.
std::string format_fixed(double x, int decimals = 6);

// A fraction as a percentage with two decimals ("12.34%"); "inf" when not finite (a gap
// with no incumbent yet).
std::string format_percent(double fraction);

// A length of time in the unit that reads best ("42 s", "3.5 min", "7.2 h", "12 days",
// "3.1e+04 years"), for projections that may run from seconds to ages.
std::string format_duration(double seconds);

}  // namespace multigoal
