#include "minlp/relaxation_rounding.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include <Eigen/Core>

#include "collocation/sampled_trajectory.hpp"
#include "collocation/transcription.hpp"
#include "model/robot_model.hpp"

namespace multigoal {

std::vector<int> completed_order(const AssignmentState& state) {
  const int n = state.size();
  std::vector<int> order(n, -1);
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if ((order[k] = state.assigned(k)) >= 0) used[order[k]] = true;
  int next = 0;
  for (int k = 0; k < n; ++k) {
    if (order[k] >= 0) continue;
    while (used[next]) ++next;
    order[k] = next;
    used[next] = true;
  }
  return order;
}

std::vector<int> greedy_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                 const std::vector<double>& x) {
  const int n = relax.num_waypoints();
  const Eigen::MatrixXd b = relax.assignment(x.data());
  std::vector<int> order(n, -1);
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if ((order[k] = state.assigned(k)) >= 0) used[order[k]] = true;
  for (int k = 0; k < n; ++k) {
    if (order[k] >= 0) continue;
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!used[j] && (best < 0 || b(k, j) > b(k, best))) best = j;
    order[k] = best;
    used[best] = true;
  }
  return order;
}

std::vector<int> proximity_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                    const std::vector<double>& x) {
  constexpr int kSamples = 400;
  const int n = relax.num_waypoints();
  const FixedOrderTranscription& transcription = relax.transcription();
  const SampledTrajectory motion = transcription.sample(x.data(), kSamples);
  const RobotModel robot(transcription.setup().robot);
  std::vector<Vec2> tip(motion.size());
  for (std::size_t i = 0; i < motion.size(); ++i) tip[i] = robot.forward_kinematics({motion.q1[i], motion.q2[i]});
  const std::vector<Vec2>& points = transcription.setup().visit_points;  // placeholder order: point j is waypoint j
  std::vector<std::pair<double, int>> free_by_time;
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if (state.assigned(k) >= 0) used[state.assigned(k)] = true;
  for (int j = 0; j < n; ++j) {
    if (used[j]) continue;
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < tip.size(); ++i) {
      const double d = distance(tip[i], points[j]);
      if (d < best) best = d, nearest = i;
    }
    free_by_time.push_back({motion.t[nearest], j});
  }
  std::stable_sort(free_by_time.begin(), free_by_time.end());
  std::vector<int> order(n, -1);
  std::size_t next = 0;
  for (int k = 0; k < n; ++k) order[k] = state.assigned(k) >= 0 ? state.assigned(k) : free_by_time[next++].second;
  return order;
}

}  // namespace multigoal
