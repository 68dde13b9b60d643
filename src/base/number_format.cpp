#include "base/number_format.hpp"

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

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return "inf";
  constexpr double kMinute = 60, kHour = 3600, kDay = 86400, kYear = 365.25 * kDay;
  const auto with = [](double value, const char* unit) { return format_number(value, value < 10 ? 2 : 3) + " " + unit; };
  if (seconds < 2 * kMinute) return with(seconds, "s");
  if (seconds < 2 * kHour) return with(seconds / kMinute, "min");
  if (seconds < 2 * kDay) return with(seconds / kHour, "h");
  if (seconds < kYear) return with(seconds / kDay, "days");
  return with(seconds / kYear, "years");
}

}  // namespace multigoal
