#pragma once
// What a move does to an order's energy surrogate (energy_surrogate.hpp), estimated from
// the few phases around the hops it changes instead of the whole curve: the surrogate-only
// search (surrogate_search.hpp) ranks and screens its neighbours by it.
//
// The base is an order with its optimised surrogate durations. A neighbour is compared on
// windows: each new hop (a pair of consecutive stops the base does not have) with `reach`
// phases either side, overlapping windows merged. In a window the spline is built again
// through the neighbour's points, clamped at its ends to the base curve's joint velocities
// at those stops (reversed where the neighbour runs the other way), and its durations are
// optimised against the base's price of time: at the base's optimum every free phase has
// the same dE/dh = -price, so to first order a window that takes dT more time costs
// price * dT elsewhere, and the windows decouple. The estimate is
//   sum over windows of min (E_window + price * T_window)
//   - sum over the base's phases the neighbour no longer has outside the windows of
//     (E_phase + price * h_phase).
// Outside the windows the neighbour keeps the base's hops and their costs. The spline's
// influence decays by about 0.27 a knot, so two phases a side hold most of a change; a
// reversed run's own phases keep their energy only when the arm has no friction (the
// inverse dynamics of a time-reversed motion are the same otherwise). It is a ranking
// and a screen: an accepted move is estimated in full.

#include <optional>
#include <unordered_map>
#include <vector>

#include "model/instance.hpp"
#include "model/robot_model.hpp"
#include "solve/energy_surrogate.hpp"

namespace multigoal {

class WindowCache;  // window_cache.hpp

class WindowedSurrogate {
 public:
  // `durations`: the base order's surrogate durations (one per phase, an estimate's).
  WindowedSurrogate(const Instance& instance, const std::vector<int>& order, const std::vector<double>& durations,
                    const SurrogateOptions& options, int reach = 2);

  // The estimated change of the surrogate from the base to `neighbour`, a permutation of
  // the base's waypoints; NaN when a window's optimisation fails. With a cache, a window
  // kept there is not optimised again and the ones optimised are kept; `reused` then
  // says whether any was taken from it.
  double delta(const std::vector<int>& neighbour, WindowCache* cache = nullptr, bool* reused = nullptr) const;

  double energy() const { return energy_; }          // the base curve's, at its durations
  double time_price() const { return time_price_; }  // -dE/dh shared by its free phases

 private:
  int position(int stop) const;  // 0 start, 1..N the base's visits, N + 1 goal
  int stop_id(int position) const;  // the waypoint at a base position; -1 the start, -2 the goal

  const Instance& instance_;
  RobotModel robot_;
  SurrogateOptions options_;
  int reach_;
  int n_;  // waypoints
  std::unordered_map<int, int> position_of_id_;
  std::vector<int> order_;
  std::vector<Vec2> places_;               // workspace point of each stop
  std::vector<Vec2> points_, velocities_;  // the base curve's, per stop
  std::vector<double> durations_, cost_;   // per phase: h and E_phase + price h
  double energy_ = 0.0, time_price_ = 0.0;
  double total_cost_ = 0.0, total_time_ = 0.0;  // sums of cost_ and durations_
};

}  // namespace multigoal
