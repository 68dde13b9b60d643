#pragma once
// Text for gnuplot scripts, shared by the report's figures and the trade-off figure.

#include <string>

namespace multigoal {

// `s` as a gnuplot double-quoted string, for a noenhanced terminal (no other markup):
// quotes and backslashes escaped, newlines as \n.
std::string gnuplot_quote(const std::string& s);

}  // namespace multigoal
