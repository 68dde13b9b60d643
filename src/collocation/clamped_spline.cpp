#include "collocation/clamped_spline.hpp"

#include <algorithm>
#include <stdexcept>

namespace multigoal {

ClampedCubicSpline::ClampedCubicSpline(std::vector<double> knots, std::vector<double> values)
    : t_(std::move(knots)), y_(std::move(values)) {
  const std::size_t n = t_.size();
  if (n < 2 || y_.size() != n) throw std::invalid_argument("ClampedCubicSpline: need >= 2 knots and one value each");
  for (std::size_t i = 1; i < n; ++i)
    if (!(t_[i] > t_[i - 1])) throw std::invalid_argument("ClampedCubicSpline: knots must increase");
  // Tridiagonal system for the knot second derivatives m (Thomas algorithm); rows 0 and
  // n-1 impose y'(t_0) = y'(t_n-1) = 0.
  std::vector<double> a(n, 0.0), b(n, 0.0), c(n, 0.0), r(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double h = t_[i] - t_[i - 1];
      a[i] = h / 6.0;
      b[i] += h / 3.0;
      r[i] += -(y_[i] - y_[i - 1]) / h;
    }
    if (i + 1 < n) {
      const double h = t_[i + 1] - t_[i];
      c[i] = h / 6.0;
      b[i] += h / 3.0;
      r[i] += (y_[i + 1] - y_[i]) / h;
    }
  }
  // With zero end slopes the interior rows are the usual continuity of y', and the end
  // rows read (h/3) m0 + (h/6) m1 = (y1 - y0)/h - 0, so the signs above line up.
  for (std::size_t i = 1; i < n; ++i) {
    const double w = a[i] / b[i - 1];
    b[i] -= w * c[i - 1];
    r[i] -= w * r[i - 1];
  }
  m_.assign(n, 0.0);
  m_[n - 1] = r[n - 1] / b[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) m_[i] = (r[i] - c[i] * m_[i + 1]) / b[i];
}

ClampedCubicSpline::Sample ClampedCubicSpline::operator()(double t) const {
  t = std::clamp(t, t_.front(), t_.back());
  std::size_t i = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin();
  i = std::min(std::max<std::size_t>(i, 1), t_.size() - 1) - 1;
  const double h = t_[i + 1] - t_[i];
  const double A = (t_[i + 1] - t) / h, B = (t - t_[i]) / h;
  const double value = A * y_[i] + B * y_[i + 1] + ((A * A * A - A) * m_[i] + (B * B * B - B) * m_[i + 1]) * h * h / 6.0;
  const double slope = (y_[i + 1] - y_[i]) / h + ((1.0 - 3.0 * A * A) * m_[i] + (3.0 * B * B - 1.0) * m_[i + 1]) * h / 6.0;
  const double curvature = A * m_[i] + B * m_[i + 1];
  return {value, slope, curvature};
}

}  // namespace multigoal
