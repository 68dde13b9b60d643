#pragma once
// Small pieces shared by the summary table and the report: a result's method label, an
// order as text, printf-style number formatting, optional numbers as cells.

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "solve/result.hpp"

namespace multigoal {

// "12 11 10 ..."
inline std::string order_text(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

// A result's label: its method, plus where a fixed order came from ("order_source",
// e.g. reference:paper-bonmin), so that rows of one instance stay distinguishable:
// "fixed-order reference:paper-bonmin".
inline std::string label_of(const Result& r) {
  return r.order_source.empty() ? r.method : r.method + " " + r.order_source;
}

// One number through printf, e.g. format_number("%.6f", e).
inline std::string format_number(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A share as a percentage ("42.0%"), empty when there is none.
inline std::string share_text(const std::optional<double>& share) {
  return share ? format_number("%.1f%%", 100.0 * *share) : "";
}

// An optional number for a CSV cell: empty when there is none.
inline std::string optional_csv(const char* fmt, const std::optional<double>& v) {
  return v ? format_number(fmt, *v) : "";
}

}  // namespace multigoal
