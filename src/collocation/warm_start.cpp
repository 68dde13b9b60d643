#include "collocation/warm_start.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

#include "collocation/gauss_lobatto.hpp"

namespace multigoal {

namespace {

using Kind = PhaseSource::Kind;

// Route stop of every new stop in the old route: start 0, visits 1..N, goal N + 1.
std::vector<int> old_stops(const std::vector<int>& old_order, const std::vector<int>& new_order) {
  if (old_order.size() != new_order.size())
    throw std::invalid_argument("warm start: the orders have different lengths");
  std::map<int, int> position;
  for (std::size_t i = 0; i < old_order.size(); ++i) position[old_order[i]] = static_cast<int>(i) + 1;
  if (position.size() != old_order.size()) throw std::invalid_argument("warm start: repeated id in the old order");
  std::vector<int> stops = {0};
  for (int id : new_order) {
    auto it = position.find(id);
    if (it == position.end()) throw std::invalid_argument("warm start: id " + std::to_string(id) + " not in the old order");
    stops.push_back(it->second);
    position.erase(it);  // a repeated id in the new order is then "not in the old order"
  }
  stops.push_back(static_cast<int>(old_order.size()) + 1);
  return stops;
}

struct CubicHermite {  // on [0, h] from (q0, v0) to (q1, v1)
  double q0, v0, q1, v1, h;
  double value(double t) const {
    const double u = t / h, u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * q0 + (u3 - 2 * u2 + u) * h * v0 + (-2 * u3 + 3 * u2) * q1 + (u3 - u2) * h * v1;
  }
  double slope(double t) const {
    const double u = t / h, u2 = u * u;
    return ((6 * u2 - 6 * u) * q0 + (-6 * u2 + 6 * u) * q1) / h + (3 * u2 - 4 * u + 1) * v0 + (3 * u2 - 2 * u) * v1;
  }
  double curvature(double t) const {
    const double u = t / h;
    return ((12 * u - 6) * q0 + (-12 * u + 6) * q1) / (h * h) + ((6 * u - 4) * v0 + (6 * u - 2) * v1) / h;
  }
};

void check_layout(const FixedOrderTranscription& layout, std::size_t visits, std::size_t variables) {
  if (static_cast<std::size_t>(layout.num_phases()) != visits + 1)
    throw std::invalid_argument("warm start: the layout has " + std::to_string(layout.num_phases()) +
                                " phases, the orders " + std::to_string(visits + 1));
  if (!layout.uniform_mesh())
    throw std::invalid_argument("warm start: the layout must have the same segment count in every phase");
  if (variables != static_cast<std::size_t>(layout.num_variables()))
    throw std::invalid_argument("warm start: the old point has " + std::to_string(variables) +
                                " variables, the layout " + std::to_string(layout.num_variables()));
}

}  // namespace

std::vector<PhaseSource> phase_sources(const std::vector<int>& old_order, const std::vector<int>& new_order) {
  const std::vector<int> stops = old_stops(old_order, new_order);
  std::vector<PhaseSource> sources(stops.size() - 1);
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    if (stops[k + 1] == stops[k] + 1) sources[k] = {Kind::Copied, stops[k]};
    else if (stops[k + 1] == stops[k] - 1) sources[k] = {Kind::Reversed, stops[k + 1]};
  }
  return sources;
}

std::vector<double> warm_start_guess(const FixedOrderTranscription& layout, const std::vector<int>& old_order,
                                     const std::vector<double>& old_x, const std::vector<int>& new_order) {
  check_layout(layout, old_order.size(), old_x.size());
  const std::vector<int> stops = old_stops(old_order, new_order);
  const std::vector<PhaseSource> sources = phase_sources(old_order, new_order);
  const int S = layout.setup().segments;
  const int phases = layout.num_phases();
  const int stop_nodes = 2 * S;  // nodes per phase: stop k is node k * 2S
  std::vector<double> x(old_x.size(), 0.0);
  auto old_state = [&](int node, int c) { return old_x[layout.state_index(node, c)]; };

  // Durations: copied and reversed phases keep theirs; fresh phases share the rest
  // equally above the minimum. (Shares proportional to the joint-space distance, or to
  // its square root, took 3-15% more Ipopt iterations on random neighbours of the best
  // LAT-18 and LIN-18B orders.)
  double copied_time = 0.0;
  int fresh = 0;
  for (int k = 0; k < phases; ++k) {
    if (sources[k].kind == Kind::Fresh) {
      ++fresh;
    } else {
      x[layout.duration_index(k)] = old_x[layout.duration_index(sources[k].old_phase)];
      copied_time += x[layout.duration_index(k)];
    }
  }
  const double h_min = layout.setup().min_phase_duration;
  const double spare = fresh > 0 ? std::max(0.0, layout.setup().t_final - copied_time - fresh * h_min) : 0.0;
  for (int k = 0; k < phases; ++k)
    if (sources[k].kind == Kind::Fresh) x[layout.duration_index(k)] = h_min + spare / fresh;

  // Joint angles at the stops are the old ones; velocities follow the direction the
  // stop is passed in, or for a stop between two fresh phases, a central difference.
  std::vector<std::array<double, 4>> stop_state(phases + 1);
  for (int k = 0; k <= phases; ++k) {
    const int node = stops[k] * stop_nodes;
    for (int c = 0; c < 4; ++c) stop_state[k][c] = old_state(node, c);
    double sign = 0.0;
    if (k > 0 && sources[k - 1].kind != Kind::Fresh) sign = sources[k - 1].kind == Kind::Copied ? 1.0 : -1.0;
    if (k < phases && sources[k].kind != Kind::Fresh) sign = sources[k].kind == Kind::Copied ? 1.0 : -1.0;
    if (k == 0 || k == phases) sign = 1.0;  // at rest, fixed by the bounds
    for (int j = 0; j < 2; ++j) {
      if (sign != 0.0) {
        stop_state[k][2 + j] *= sign;
      } else {
        const double before = old_state(stops[k - 1] * stop_nodes, j), after = old_state(stops[k + 1] * stop_nodes, j);
        const double span = x[layout.duration_index(k - 1)] + x[layout.duration_index(k)];
        stop_state[k][2 + j] = (after - before) / span;
      }
    }
  }

  for (int k = 0; k < phases; ++k) {
    const PhaseSource& src = sources[k];
    const double h = x[layout.duration_index(k)];
    const double H = h / S;
    for (int i = 0; i <= 2 * S; ++i) {
      const int node = k * stop_nodes + i;
      for (int c = 0; c < 4; ++c) {
        double v;
        if (src.kind == Kind::Copied) {
          v = old_state(src.old_phase * stop_nodes + i, c);
        } else if (src.kind == Kind::Reversed) {
          v = old_state(src.old_phase * stop_nodes + 2 * S - i, c) * (c < 2 ? 1.0 : -1.0);
        } else {
          const int j = c % 2;
          const CubicHermite curve{stop_state[k][j], stop_state[k][2 + j], stop_state[k + 1][j], stop_state[k + 1][2 + j], h};
          v = c < 2 ? curve.value(0.5 * H * i) : curve.slope(0.5 * H * i);
        }
        x[layout.state_index(node, c)] = v;
      }
    }
    for (int point = 0; point <= 4 * S; ++point) {
      for (int j = 0; j < 2; ++j) {
        double v;
        if (src.kind == Kind::Copied) {
          v = old_x[layout.control_index(src.old_phase, point, j)];
        } else if (src.kind == Kind::Reversed) {
          v = old_x[layout.control_index(src.old_phase, 4 * S - point, j)];
        } else {
          const int s = std::min(point / 4, S - 1);
          const double t = H * (s + 0.5 * (gl5::kPointTau[point - 4 * s] + 1.0));
          const CubicHermite curve{stop_state[k][j], stop_state[k][2 + j], stop_state[k + 1][j], stop_state[k + 1][2 + j], h};
          v = curve.curvature(t);
        }
        x[layout.control_index(k, point, j)] = v;
      }
    }
  }
  // Stops shared by a copied or reversed phase and a fresh one take the stop state, so
  // that both phases meet there (a copied phase ends on the same old node anyway).
  for (int k = 0; k <= phases; ++k)
    for (int c = 0; c < 4; ++c) x[layout.state_index(k * stop_nodes, c)] = stop_state[k][c];
  return x;
}

NlpPoint warm_start_point(const FixedOrderTranscription& layout, const std::vector<int>& old_order,
                          const NlpPoint& old, const std::vector<int>& new_order) {
  NlpPoint point;
  point.x = warm_start_guess(layout, old_order, old.x, new_order);
  const std::size_t n = old.x.size();
  if (old.z_lower.size() != n || old.z_upper.size() != n ||
      old.multipliers.size() != static_cast<std::size_t>(layout.num_constraints()))
    throw std::invalid_argument("warm start: the old point has no duals of the layout's size");
  const std::vector<int> stops = old_stops(old_order, new_order);
  const std::vector<PhaseSource> sources = phase_sources(old_order, new_order);
  const int S = layout.setup().segments;
  const int phases = layout.num_phases();

  // Bound multipliers: only the durations have finite bounds that are not fixings.
  point.z_lower.assign(n, 0.0);
  point.z_upper.assign(n, 0.0);
  point.multipliers.assign(old.multipliers.size(), 0.0);
  for (int k = 0; k < phases; ++k) {
    const PhaseSource& src = sources[k];
    if (src.kind == Kind::Fresh) continue;
    point.z_lower[layout.duration_index(k)] = old.z_lower[layout.duration_index(src.old_phase)];
    point.z_upper[layout.duration_index(k)] = old.z_upper[layout.duration_index(src.old_phase)];
    for (int s = 0; s < S; ++s)
      for (int d = 0; d < 2; ++d)
        for (int c = 0; c < 4; ++c) {
          double m;
          if (src.kind == Kind::Copied) {
            m = old.multipliers[layout.defect_row(src.old_phase, s, d, c)];
          } else {
            // Traversed backwards, the defect at collocation point d of segment s is the
            // other collocation point's defect of the mirrored segment, negated for the
            // position rows (their slope qd changed sign).
            m = old.multipliers[layout.defect_row(src.old_phase, S - 1 - s, 1 - d, c)] * (c < 2 ? -1.0 : 1.0);
          }
          point.multipliers[layout.defect_row(k, s, d, c)] = m;
        }
  }
  // Waypoint rows: the multiplier of each waypoint (and the goal) travels with it.
  for (int k = 1; k <= phases; ++k)
    for (int r = 0; r < 2; ++r)
      point.multipliers[layout.waypoint_row(k - 1) + r] = old.multipliers[layout.waypoint_row(stops[k] - 1) + r];
  point.multipliers.back() = old.multipliers.back();  // sum of durations
  return point;
}

}  // namespace multigoal
