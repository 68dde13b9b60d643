#include "number_format.hpp"

#include <cmath>
#include <cstdio>

namespace multigoal {

std::string format_number(double x, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}

std::string format_fixed(double x, int decimals) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string format_percent(double fraction) {
  if (!std::isfinite(fraction)) return "inf";
  return format_fixed(100 * fraction, 2) + "%";
}

}  // namespace multigoal
