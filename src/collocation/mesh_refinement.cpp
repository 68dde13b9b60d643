#include "collocation/mesh_refinement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "collocation/gauss_lobatto.hpp"

namespace multigoal {

namespace {

// 8-point Gauss-Legendre rule on [-1, 1] (exact to degree 15): nodes and weights.
constexpr std::array<double, 8> kLegendreTau = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                                -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                                0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kLegendreWeight = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                                   0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                                   0.2223810344533745, 0.1012285362903763};

double squared_norm(const Vec2& v) { return v[0] * v[0] + v[1] * v[1]; }

// Aim below the tolerance so that one pass usually suffices.
constexpr double kSafety = 1.25;

}  // namespace

std::vector<PhaseErrorEstimate> estimate_phase_errors(const FixedOrderTranscription& tr, const double* x) {
  const double reach = tr.setup().robot.l1 + tr.setup().robot.l2;
  std::vector<PhaseErrorEstimate> out(tr.num_phases());
  for (int p = 0; p < tr.num_phases(); ++p) {
    const double H = x[tr.duration_index(p)] / tr.segments_in(p);
    // The drift is the largest excursion of the running integral of q_rate - qd over the
    // phase, read at every half segment (the difference is a polynomial of degree 5 on a
    // segment, so the 8-point rule on each half integrates it exactly). Its sign changes
    // inside a segment, so the running integral is far smaller than the integral of its
    // absolute value would be, and it is what a replay of the phase sees.
    std::array<double, 2> running = {0.0, 0.0};
    double drift = 0.0, fine = 0.0, lobatto = 0.0, violation = 0.0;
    const JointLimits& limits = tr.setup().robot.limits;
    const bool limited = limits.any();
    for (int s = 0; s < tr.segments_in(p); ++s) {
      for (int half = 0; half < 2; ++half) {
        for (std::size_t i = 0; i < kLegendreTau.size(); ++i) {
          const double tau = 0.5 * (kLegendreTau[i] + (half == 0 ? -1.0 : 1.0));
          const auto point = tr.interpolate_segment(x, p, s, tau);
          const double w = 0.25 * H * kLegendreWeight[i];
          for (int j = 0; j < 2; ++j) running[j] += w * (point.q_rate[j] - point.qd[j]);
          const Vec2 torque = tr.torque(point);
          fine += w * squared_norm(torque);
          if (limited) violation = std::max(violation, relative_limit_violation(limits, point.q, point.qd, torque));
        }
        drift = std::max({drift, std::abs(running[0]), std::abs(running[1])});
      }
      for (std::size_t m = 0; m < gl5::kPointTau.size(); ++m)
        lobatto += H * gl5::kQuadratureWeight[m] * squared_norm(tr.torque(tr.interpolate_segment(x, p, s, gl5::kPointTau[m])));
    }
    out[p].drift_m = reach * drift;
    out[p].energy_gap = std::abs(fine - lobatto);
    out[p].energy = fine;
    out[p].limit_violation = violation;
  }
  return out;
}

double relative_limit_violation(const JointLimits& limits, const Vec2& q, const Vec2& qd, const Vec2& tau) {
  double worst = 0.0;
  for (int j = 0; j < 2; ++j) {
    if (std::isfinite(limits.torque[j])) worst = std::max(worst, (std::abs(tau[j]) - limits.torque[j]) / limits.torque[j]);
    if (std::isfinite(limits.speed[j])) worst = std::max(worst, (std::abs(qd[j]) - limits.speed[j]) / limits.speed[j]);
    const double lo = limits.position_lower[j], hi = limits.position_upper[j];
    if (std::isfinite(lo) || std::isfinite(hi)) {
      const double width = std::isfinite(lo) && std::isfinite(hi) ? hi - lo : 1.0;
      worst = std::max({worst, (lo - q[j]) / width, (q[j] - hi) / width});
    }
  }
  return worst;
}

std::vector<double> tolerance_ratios(const std::vector<PhaseErrorEstimate>& errors, double tolerance,
                                     double reach, double limit_tolerance) {
  double total = 0.0;
  for (const auto& e : errors) total += e.energy;
  const double phases = static_cast<double>(errors.size());
  // A motion with (almost) no energy has no relative energy error to speak of: the gap is
  // then judged against an energy of 1e-12, which any real gap exceeds.
  const double energy_share = tolerance * std::max(total, 1e-12) / phases;
  std::vector<double> ratios;
  for (const auto& e : errors)
    ratios.push_back(std::max({e.drift_m / (tolerance * reach), e.energy_gap / energy_share,
                               e.limit_violation / limit_tolerance}));
  return ratios;
}

std::vector<int> refined_segment_counts(const std::vector<int>& segments, const std::vector<double>& ratios,
                                        int max_segments, double order) {
  if (segments.size() != ratios.size()) throw std::invalid_argument("refined_segment_counts: one ratio per phase");
  std::vector<int> next = segments;
  for (std::size_t p = 0; p < segments.size(); ++p) {
    if (ratios[p] <= 1.0) continue;  // a NaN ratio refines too: it is not a met tolerance
    const double factor = std::isfinite(ratios[p]) ? std::pow(kSafety * ratios[p], 1.0 / order) : 4.0;
    const int wanted = static_cast<int>(std::ceil(segments[p] * std::min(factor, 4.0)));
    next[p] = std::min(max_segments, std::max(segments[p] + 1, wanted));
  }
  return next;
}

std::vector<double> transfer_solution(const FixedOrderTranscription& from, const double* x,
                                      const FixedOrderTranscription& to) {
  if (from.num_phases() != to.num_phases())
    throw std::invalid_argument("transfer_solution: the two transcriptions have different phase counts");
  std::vector<double> y(to.num_variables(), 0.0);
  for (int p = 0; p < to.num_phases(); ++p) {
    const double h = x[from.duration_index(p)];
    y[to.duration_index(p)] = h;
    const int S = to.segments_in(p);
    const double H = h / S;
    for (int point = 0; point <= 4 * S; ++point) {
      const int s = std::min(point / 4, S - 1);
      const double local = std::clamp(H * (s + 0.5 * (gl5::kPointTau[point - 4 * s] + 1.0)), 0.0, h);
      const auto value = from.interpolate(x, p, local);
      for (int j = 0; j < 2; ++j) {
        y[to.control_index(p, point, j)] = value.qdd[j];
        if (point % 2 == 0) {
          const int node = to.first_node(p) + point / 2;
          y[to.state_index(node, j)] = value.q[j];
          y[to.state_index(node, 2 + j)] = value.qd[j];
        }
      }
    }
  }
  return y;
}

}  // namespace multigoal
