#include "number_format.hpp"

#include <cstdio>

namespace multigoal {

std::string format_number(double x, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}

}  // namespace multigoal
