#pragma once
// The median of a sample: what the benchmark history, the batches of baselines and the
// surrogate's rank study summarise repeated measurements by.

#include <algorithm>
#include <limits>
#include <vector>

namespace multigoal {

// The middle value of `v` (the mean of the two middle values for an even count); NaN for
// an empty sample.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace multigoal
