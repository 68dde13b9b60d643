#pragma once
// Uniform samples of a motion: what a transcription reads off its solution and what a
// result file carries.

#include <cstddef>
#include <vector>

namespace multigoal {

// Uniform samples of the motion over [0, t_final], both ends included.
struct SampledTrajectory {
  std::vector<double> t, q1, q2, dq1, dq2, tau1, tau2;
  std::size_t size() const { return t.size(); }
};

}  // namespace multigoal
