#include "heuristic/windowed_surrogate.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <numeric>
#include <stdexcept>

#include "heuristic/window_cache.hpp"

namespace multigoal {

namespace {

// One window's problem: min over h = h_min + exp(z) of E(h) + price * sum h, the spline
// clamped to the given end velocities.
struct WindowProblem {
  const RobotModel* robot = nullptr;
  const std::vector<Vec2>* points = nullptr;
  SplineEnds ends;
  int quadrature_points = 0;
  double min_duration = 0.0, price = 0.0;
  std::vector<double> h, g;
};

double window_objective(unsigned n, const double* z, double* grad, void* data) {
  auto* w = static_cast<WindowProblem*>(data);
  w->h.resize(n);
  for (unsigned i = 0; i < n; ++i) w->h[i] = w->min_duration + std::exp(z[i]);
  const double e = surrogate_curve_energy(*w->robot, *w->points, w->h, w->quadrature_points, grad ? &w->g : nullptr,
                                          w->ends);
  double time = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    time += w->h[i];
    if (grad) grad[i] = (w->g[i] + w->price) * (w->h[i] - w->min_duration);
  }
  return std::isfinite(e) ? e + w->price * time : HUGE_VAL;
}

// The base stops either side of a window's end that its cache key names: the spline's
// influence decays by about 0.27 a knot, so beyond two the end velocity hardly changes.
constexpr int kKeyContext = 2;

}  // namespace

WindowedSurrogate::WindowedSurrogate(const Instance& instance, const std::vector<int>& order,
                                     const std::vector<double>& durations, const SurrogateOptions& options, int reach)
    : instance_(instance), robot_(instance.robot), options_(options), reach_(reach),
      n_(static_cast<int>(order.size())), order_(order) {
  if (durations.size() != order.size() + 1) throw std::invalid_argument("WindowedSurrogate: one duration per phase");
  if (reach < 1) throw std::invalid_argument("WindowedSurrogate: reach >= 1");
  places_.push_back(instance.start);
  for (int k = 0; k < n_; ++k) {
    position_of_id_[order[k]] = k + 1;
    places_.push_back(instance.waypoints.at(instance.index_of(order[k])).p);
  }
  places_.push_back(instance.goal);
  points_ = surrogate_joint_points(instance, order);
  durations_ = durations;
  std::vector<double> gradient, phase_energy;
  energy_ = surrogate_curve_energy(robot_, points_, durations_, options.quadrature_points, &gradient, {}, &phase_energy,
                                   &velocities_);
  // The price of time: the mean of -dE/dh weighted as the surrogate's softmax weights
  // the phases, which at its optimum is every free phase's own -dE/dh.
  double weight = 0.0, weighted = 0.0;
  for (std::size_t p = 0; p < durations_.size(); ++p) {
    const double w = std::max(durations_[p] - options.min_phase_duration, 0.0);
    weight += w;
    weighted += w * gradient[p];
  }
  time_price_ = weight > 0.0 ? -weighted / weight : 0.0;
  cost_.resize(durations_.size());
  for (std::size_t p = 0; p < durations_.size(); ++p) cost_[p] = phase_energy[p] + time_price_ * durations_[p];
  total_cost_ = std::accumulate(cost_.begin(), cost_.end(), 0.0);
  total_time_ = std::accumulate(durations_.begin(), durations_.end(), 0.0);
}

int WindowedSurrogate::position(int id) const {
  auto it = position_of_id_.find(id);
  if (it == position_of_id_.end()) throw std::invalid_argument("WindowedSurrogate: a waypoint the base does not visit");
  return it->second;
}

int WindowedSurrogate::stop_id(int position) const {
  return position == 0 ? -1 : position == n_ + 1 ? -2 : order_[position - 1];
}

double WindowedSurrogate::delta(const std::vector<int>& neighbour, WindowCache* cache, bool* reused) const {
  if (reused) *reused = false;
  if (static_cast<int>(neighbour.size()) != n_) throw std::invalid_argument("WindowedSurrogate: not a neighbour");
  const int stops = n_ + 2;
  // The base position of each of the neighbour's stops.
  std::vector<int> at(stops);
  at[0] = 0;
  at[stops - 1] = stops - 1;
  for (int k = 0; k < n_; ++k) at[k + 1] = position(neighbour[k]);
  auto base_hop = [&](int p) { return std::abs(at[p] - at[p + 1]) == 1; };  // phase p of the neighbour
  // Windows of phases around the new hops, merged where they touch.
  std::vector<std::pair<int, int>> windows;
  for (int p = 0; p <= n_; ++p) {
    if (base_hop(p)) continue;
    const int first = std::max(p - reach_, 0), last = std::min(p + reach_, n_);
    if (!windows.empty() && first <= windows.back().second + 1) windows.back().second = last;
    else windows.emplace_back(first, last);
  }
  if (windows.empty()) return 0.0;
  // The base's cost that the windows replace: all of it but the neighbour's phases
  // outside them, which are base hops (phase min(a, b) of the base between a and b).
  double replaced = total_cost_, time_freed = total_time_;
  std::size_t w = 0;
  for (int p = 0; p <= n_; ++p) {
    while (w < windows.size() && windows[w].second < p) ++w;
    if (w < windows.size() && windows[w].first <= p) continue;
    const int base_phase = std::min(at[p], at[p + 1]);
    replaced -= cost_[base_phase];
    time_freed -= durations_[base_phase];
  }
  // Inside the windows the base hops keep their durations; the new hops start with what
  // is left by the square root of their joint-space length (as inherited_durations).
  std::vector<std::vector<Vec2>> points(windows.size());
  std::vector<std::vector<double>> initial(windows.size());
  std::vector<std::pair<std::size_t, int>> fresh;  // (window, phase in it)
  std::vector<double> fresh_weight;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const auto [first, last] = windows[i];
    points[i].push_back(points_[at[first]]);
    for (int k = first + 1; k <= last + 1; ++k) {
      const std::optional<Vec2> q = robot_.next_configuration(places_[at[k]], instance_.elbow, points[i].back());
      if (!q) return std::numeric_limits<double>::quiet_NaN();
      points[i].push_back(*q);
    }
    for (int p = first; p <= last; ++p) {
      if (base_hop(p)) {
        const double h = durations_[std::min(at[p], at[p + 1])];
        initial[i].push_back(h);
        time_freed -= h;
      } else {
        const Vec2& a = points[i][p - first];
        const Vec2& b = points[i][p - first + 1];
        fresh.emplace_back(i, p - first);
        fresh_weight.push_back(std::sqrt(std::hypot(b[0] - a[0], b[1] - a[1])) + 1e-6);
        initial[i].push_back(0.0);
      }
    }
  }
  const double weights = std::accumulate(fresh_weight.begin(), fresh_weight.end(), 0.0);
  const double share = std::max(time_freed, options_.min_phase_duration * static_cast<double>(fresh.size()));
  for (std::size_t f = 0; f < fresh.size(); ++f)
    initial[fresh[f].first][fresh[f].second] =
        std::max(share * fresh_weight[f] / weights, 1.5 * options_.min_phase_duration);

  double estimate = -replaced;
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const auto [first, last] = windows[i];
    WindowProblem problem;
    problem.robot = &robot_;
    problem.points = &points[i];
    problem.quadrature_points = options_.quadrature_points;
    problem.min_duration = options_.min_phase_duration;
    problem.price = time_price_;
    // The end velocities: the base curve's at that stop, with the sign of the direction
    // the neighbour passes it in; the start and the goal are at rest.
    auto velocity = [&](int k, int inside) -> std::optional<Vec2> {
      if (k == 0 || k == stops - 1) return Vec2{0.0, 0.0};
      const Vec2& v = velocities_[at[k]];
      const bool forward = (inside > k) == (at[inside] > at[k]);
      if (std::abs(at[inside] - at[k]) != 1) return std::nullopt;  // not a base hop: cannot happen
      return forward ? v : Vec2{-v[0], -v[1]};
    };
    const std::optional<Vec2> left = velocity(first, first + 1), right = velocity(last + 1, last);
    if (!left || !right) return std::numeric_limits<double>::quiet_NaN();
    // The key: the stops in the window, then the base's stops around each of its ends.
    std::vector<int> key;
    if (cache) {
      for (int k = first; k <= last + 1; ++k) key.push_back(stop_id(at[k]));
      for (int end : {at[first], at[last + 1]}) {
        key.push_back(-3);  // a separator no stop has
        for (int b = std::max(end - kKeyContext, 0); b <= std::min(end + kKeyContext, stops - 1); ++b)
          key.push_back(stop_id(b));
      }
      if (const WindowCache::Window* kept = cache->find(key)) {
        estimate += kept->energy + time_price_ * kept->time;
        if (reused) *reused = true;
        continue;
      }
    }
    problem.ends = {*left, *right};
    const unsigned m = static_cast<unsigned>(last - first + 1);
    std::vector<double> z(m);
    for (unsigned j = 0; j < m; ++j) z[j] = std::log(std::max(initial[i][j] - problem.min_duration, 1e-12));
    nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, m);
    if (!opt) throw std::bad_alloc();
    nlopt_set_min_objective(opt, window_objective, &problem);
    nlopt_set_ftol_rel(opt, 1e-6);
    nlopt_set_maxeval(opt, 200);
    double value = HUGE_VAL;
    const nlopt_result result = nlopt_optimize(opt, z.data(), &value);
    nlopt_destroy(opt);
    if (result < 0 && result != NLOPT_ROUNDOFF_LIMITED) value = window_objective(m, z.data(), nullptr, &problem);
    if (!std::isfinite(value)) return std::numeric_limits<double>::quiet_NaN();
    estimate += value;
    if (cache) {
      double time = 0.0;
      for (unsigned j = 0; j < m; ++j) time += problem.min_duration + std::exp(z[j]);
      cache->keep(std::move(key), {value - time_price_ * time, time});
    }
  }
  return estimate;
}

}  // namespace multigoal
