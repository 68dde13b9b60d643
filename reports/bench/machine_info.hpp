#pragma once
// What a benchmark row records of the machine it ran on.

#include <string>

namespace multigoal {

// The processor's model name from /proc/cpuinfo; empty when it says none.
std::string cpu_model();
// This machine's host name, or "unknown".
std::string host_name();

}  // namespace multigoal
