// The GL5 collocation and its transcription, each checked against something computed
// independently: polynomials the interpolant must reproduce, exact polynomial motions
// the defects must accept, a fine Simpson quadrature of the inverse dynamics, central
// finite differences of the derivatives, and the exact solution of a linear ODE.

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "collocation/gauss_lobatto.hpp"
#include "collocation/transcription.hpp"
#include "model/robot_model.hpp"

namespace multigoal {
namespace {

// ---------------------------------------------------------------------------------------
// The interpolant and the coefficient tables.

// A polynomial in one variable with its first derivative.
struct Poly {
  std::vector<double> c;  // c[k] multiplies x^k
  double value(double x) const {
    double v = 0.0;
    for (std::size_t k = c.size(); k-- > 0;) v = v * x + c[k];
    return v;
  }
  double slope(double x) const {
    double v = 0.0;
    for (std::size_t k = c.size(); k-- > 1;) v = v * x + k * c[k];
    return v;
  }
};

Poly random_poly(std::mt19937& rng, int degree) {
  std::uniform_real_distribution<double> coef(-2.0, 2.0);
  Poly p;
  for (int k = 0; k <= degree; ++k) p.c.push_back(coef(rng));
  return p;
}

TEST(GaussLobatto, HermiteQuinticReproducesPolynomialsUpToDegreeFive) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tau_dist(-1.0, 1.0);
  for (int degree = 0; degree <= 5; ++degree) {
    for (int trial = 0; trial < 20; ++trial) {
      const Poly p = random_poly(rng, degree);
      const std::array<double, 3> y = {p.value(-1.0), p.value(0.0), p.value(1.0)};
      const std::array<double, 3> dy = {p.slope(-1.0), p.slope(0.0), p.slope(1.0)};
      for (int k = 0; k < 5; ++k) {
        const double tau = tau_dist(rng);
        const auto h = gl5::hermite_quintic(y, dy, tau);
        EXPECT_NEAR(h.value, p.value(tau), 1e-12) << "degree " << degree << " tau " << tau;
        EXPECT_NEAR(h.slope, p.slope(tau), 1e-12) << "degree " << degree << " tau " << tau;
      }
      // The nodes themselves.
      for (int i = 0; i < 3; ++i) {
        const auto h = gl5::hermite_quintic(y, dy, -1.0 + i);
        EXPECT_NEAR(h.value, y[i], 1e-13);
        EXPECT_NEAR(h.slope, dy[i], 1e-13);
      }
    }
  }
}

TEST(GaussLobatto, HermiteQuinticDoesNotReproduceDegreeSix) {
  // tau^6 - its interpolant = tau^2 (tau^2 - 1)^2, which is not zero between the nodes.
  const Poly p{{0, 0, 0, 0, 0, 0, 1}};
  const std::array<double, 3> y = {p.value(-1.0), p.value(0.0), p.value(1.0)};
  const std::array<double, 3> dy = {p.slope(-1.0), p.slope(0.0), p.slope(1.0)};
  const double tau = 0.5;
  const auto h = gl5::hermite_quintic(y, dy, tau);
  EXPECT_NEAR(p.value(tau) - h.value, tau * tau * std::pow(tau * tau - 1.0, 2), 1e-13);
}

TEST(GaussLobatto, InterpolationRowsAreTheHermiteValuesAtTheCollocationPoints) {
  // With local time tau = 2 (t - t_mid) / h, dy/dtau = (h / 2) f.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0), hd(0.01, 2.0);
  const double taus[2] = {-std::sqrt(3.0 / 7.0), std::sqrt(3.0 / 7.0)};
  for (int trial = 0; trial < 50; ++trial) {
    const std::array<double, 3> x = {u(rng), u(rng), u(rng)};
    const std::array<double, 3> f = {u(rng), u(rng), u(rng)};
    const double h = hd(rng);
    const std::array<double, 3> slope = {0.5 * h * f[0], 0.5 * h * f[1], 0.5 * h * f[2]};
    for (int i = 0; i < 2; ++i) {
      const auto& row = gl5::kInterpolation[i];
      double formula = 0.0;
      for (int j = 0; j < 3; ++j) formula += row.A[j] * x[j] + h * row.B[j] * f[j];
      EXPECT_NEAR(gl5::hermite_quintic(x, slope, taus[i]).value, formula, 1e-12) << "row " << i;
    }
  }
  EXPECT_DOUBLE_EQ(gl5::kCollocationTau, std::sqrt(3.0 / 7.0));
  EXPECT_DOUBLE_EQ(gl5::kPointTau[1], -std::sqrt(3.0 / 7.0));
  EXPECT_DOUBLE_EQ(gl5::kPointTau[3], std::sqrt(3.0 / 7.0));
}

TEST(GaussLobatto, DefectRowsAreTheScaledSlopeMismatchAtTheCollocationPoints) {
  // docs/formulation.md, section 3: D_i = (49/180) h (f(x_ci, u_ci) - p'(t_ci)), with p' = (2/h) dp/dtau.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-3.0, 3.0), hd(0.01, 2.0);
  const double taus[2] = {-std::sqrt(3.0 / 7.0), std::sqrt(3.0 / 7.0)};
  for (int trial = 0; trial < 50; ++trial) {
    const std::array<double, 3> x = {u(rng), u(rng), u(rng)};
    const std::array<double, 3> f = {u(rng), u(rng), u(rng)};
    const double h = hd(rng);
    const std::array<double, 3> slope = {0.5 * h * f[0], 0.5 * h * f[1], 0.5 * h * f[2]};
    for (int i = 0; i < 2; ++i) {
      const double f_colloc = u(rng);  // independent: the dynamics at the collocation point
      const auto& row = gl5::kDefect[i];
      double table = h * gl5::kDefectCollocationWeight * f_colloc;
      for (int j = 0; j < 3; ++j) table += row.C[j] * x[j] + h * row.E[j] * f[j];
      const double p_dot = 2.0 / h * gl5::hermite_quintic(x, slope, taus[i]).slope;
      EXPECT_NEAR(table, 49.0 / 180.0 * h * (f_colloc - p_dot), 1e-11) << "row " << i;
    }
  }
}

TEST(GaussLobatto, QuadratureWeightsAreExactToDegreeSevenOnly) {
  // (1/2) integral_{-1}^{1} tau^k dtau = 1/(k+1) for even k, 0 for odd k.
  for (int k = 0; k <= 9; ++k) {
    double rule = 0.0;
    for (int i = 0; i < 5; ++i) rule += gl5::kQuadratureWeight[i] * std::pow(gl5::kPointTau[i], k);
    const double exact = k % 2 == 0 ? 1.0 / (k + 1) : 0.0;
    if (k <= 7) {
      EXPECT_NEAR(rule, exact, 1e-15) << "degree " << k;
    } else if (k == 8) {
      EXPECT_GT(std::abs(rule - exact), 1e-4) << "degree 8 cannot be exact for 5 Lobatto points";
    }
  }
}

// ---------------------------------------------------------------------------------------
// Exact polynomial motions loaded into the transcription.

TranscriptionSetup make_setup(int visits, int segments, const RobotParams& robot = RobotParams{}) {
  const RobotModel model(robot);
  TranscriptionSetup s;
  s.robot = robot;
  s.start_q = *model.inverse_kinematics({1.0843, 0.459365}, Elbow::Down);
  const std::vector<Vec2> points = {{0.6, 0.9}, {-0.3, 1.2}, {0.2, 0.7}};
  s.visit_points.assign(points.begin(), points.begin() + visits);
  s.goal = {0.637747, 0.174476};
  s.t_final = 2.5;
  s.segments = segments;
  return s;
}

// q_j(t) = sum_k a_jk (t / T)^k, one polynomial across all phases.
struct PolyMotion {
  double T;
  std::array<Poly, 2> q;  // in u = t / T
  Vec2 pos(double t) const { return {q[0].value(t / T), q[1].value(t / T)}; }
  Vec2 vel(double t) const { return {q[0].slope(t / T) / T, q[1].slope(t / T) / T}; }
  Vec2 acc(double t) const {
    Vec2 a;
    for (int j = 0; j < 2; ++j) {
      double v = 0.0;
      const auto& c = q[j].c;
      for (std::size_t k = c.size(); k-- > 2;) v = v * (t / T) + k * (k - 1) * c[k];
      a[j] = v / (T * T);
    }
    return a;
  }
};

PolyMotion make_motion(double T, int degree, unsigned seed) {
  std::mt19937 rng(seed);
  PolyMotion m{T, {random_poly(rng, degree), random_poly(rng, degree)}};
  // Make the top coefficient clearly non-zero so "degree" is the true degree.
  for (auto& p : m.q) p.c[degree] = p.c[degree] >= 0 ? 1.0 + p.c[degree] : -1.0 + p.c[degree];
  return m;
}

// Durations that differ from phase to phase and sum to t_final.
std::vector<double> uneven_durations(int phases, double t_final) {
  std::vector<double> h(phases);
  double sum = 0.0;
  for (int p = 0; p < phases; ++p) sum += (h[p] = 1.0 + 0.37 * p + 0.2 * (p % 2));
  for (double& v : h) v *= t_final / sum;
  return h;
}

std::vector<double> load_motion(const FixedOrderTranscription& tr, const PolyMotion& m,
                                const std::vector<double>& h) {
  const int S = tr.setup().segments;
  std::vector<double> x(tr.num_variables(), 0.0);
  double begin = 0.0;
  for (int p = 0; p < tr.num_phases(); ++p) {
    x[tr.duration_index(p)] = h[p];
    const double H = h[p] / S;
    for (int j = 0; j <= 2 * S; ++j) {
      const int node = p * 2 * S + j;
      const double t = begin + 0.5 * H * j;
      const Vec2 q = m.pos(t), qd = m.vel(t);
      for (int c = 0; c < 2; ++c) {
        x[tr.state_index(node, c)] = q[c];
        x[tr.state_index(node, 2 + c)] = qd[c];
      }
    }
    for (int point = 0; point <= 4 * S; ++point) {
      const int s = std::min(point / 4, S - 1);
      const double tau = gl5::kPointTau[point - 4 * s];
      const double t = begin + H * (s + 0.5 * (tau + 1.0));
      const Vec2 a = m.acc(t);
      for (int c = 0; c < 2; ++c) x[tr.control_index(p, point, c)] = a[c];
    }
    begin += h[p];
  }
  return x;
}

double max_defect(const FixedOrderTranscription& tr, const std::vector<double>& x) {
  std::vector<double> g(tr.num_constraints());
  tr.constraints(x.data(), g.data());
  double worst = 0.0;
  for (int r = 0; r < tr.waypoint_row(0); ++r) worst = std::max(worst, std::abs(g[r]));
  return worst;
}

TEST(Transcription, LayoutCounts) {
  for (int visits = 1; visits <= 3; ++visits) {
    for (int S : {1, 2, 3}) {
      const FixedOrderTranscription tr(make_setup(visits, S));
      const int P = visits + 1;
      EXPECT_EQ(tr.num_phases(), P);
      EXPECT_EQ(tr.num_nodes(), P * 2 * S + 1);
      EXPECT_EQ(tr.num_variables(), P + 4 * (P * 2 * S + 1) + P * (4 * S + 1) * 2);
      // 8 defects per segment, 2 rows per visit and for the goal, 1 for the sum of durations.
      EXPECT_EQ(tr.waypoint_row(0), 8 * S * P);
      EXPECT_EQ(tr.num_constraints(), 8 * S * P + 2 * P + 1);
      // The last control index is the last variable.
      EXPECT_EQ(tr.control_index(P - 1, 4 * S, 1), tr.num_variables() - 1);
      EXPECT_EQ(tr.state_index(tr.num_nodes() - 1, 3), tr.control_index(0, 0, 0) - 1);
    }
  }
}

TEST(Transcription, DefectsVanishOnDegreeFivePolynomialMotionOnly) {
  double worst_exact = 0.0, least_sixth = 1e300;
  for (int visits = 1; visits <= 3; ++visits) {
    for (int S : {1, 2, 3}) {
      const FixedOrderTranscription tr(make_setup(visits, S));
      const auto h = uneven_durations(tr.num_phases(), tr.setup().t_final);
      const double exact = max_defect(tr, load_motion(tr, make_motion(tr.setup().t_final, 5, 100 + S), h));
      EXPECT_LT(exact, 1e-10) << visits << " visits, S = " << S;
      // A degree-6 term of clear size (sixth derivative 720 * 20 / T^6 = 59 rad/s^6), so
      // that even the shortest segments here (about 0.2 s) show it. Measured smallest
      // degree-6 defect: 9e-8 (3 visits, S = 3); largest degree-5 defect: 3e-15.
      PolyMotion m6 = make_motion(tr.setup().t_final, 6, 200 + S);
      for (auto& p : m6.q) p.c[6] = p.c[6] > 0 ? 20.0 : -20.0;
      const double sixth = max_defect(tr, load_motion(tr, m6, h));
      EXPECT_GT(sixth, 1e-8) << visits << " visits, S = " << S;
      worst_exact = std::max(worst_exact, exact);
      least_sixth = std::min(least_sixth, sixth);
    }
  }
  std::cout << "max defect, degree 5: " << worst_exact << "; smallest max defect, degree 6: " << least_sixth << '\n';
}

TEST(Transcription, PointConstraintsAndDurationSumOnPolynomialMotion) {
  const FixedOrderTranscription tr(make_setup(2, 2));
  const RobotModel model(tr.setup().robot);
  const PolyMotion m = make_motion(tr.setup().t_final, 5, 5);
  const auto h = uneven_durations(tr.num_phases(), tr.setup().t_final);
  const auto x = load_motion(tr, m, h);
  std::vector<double> g(tr.num_constraints());
  tr.constraints(x.data(), g.data());
  double t = 0.0;
  for (int k = 0; k < tr.num_phases(); ++k) {
    t += h[k];
    const Vec2 p = model.forward_kinematics(m.pos(t));
    const Vec2 target = k + 1 < tr.num_phases() ? tr.setup().visit_points[k] : tr.setup().goal;
    EXPECT_NEAR(g[tr.waypoint_row(k)], p[0] - target[0], 1e-12);
    EXPECT_NEAR(g[tr.waypoint_row(k) + 1], p[1] - target[1], 1e-12);
  }
  EXPECT_NEAR(g.back(), tr.setup().t_final, 1e-12);
  const auto passage = tr.passage_times(x.data());
  ASSERT_EQ(passage.size(), 2u);
  EXPECT_NEAR(passage[0], h[0], 1e-15);
  EXPECT_NEAR(passage[1], h[0] + h[1], 1e-15);
}

TEST(Transcription, SampleReproducesPolynomialMotion) {
  const FixedOrderTranscription tr(make_setup(2, 2));
  const RobotModel model(tr.setup().robot);
  const PolyMotion m = make_motion(tr.setup().t_final, 5, 9);
  const auto x = load_motion(tr, m, uneven_durations(tr.num_phases(), tr.setup().t_final));
  const SampledTrajectory s = tr.sample(x.data(), 301);
  ASSERT_EQ(s.size(), 301u);
  EXPECT_DOUBLE_EQ(s.t.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.t.back(), tr.setup().t_final);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double t = s.t[i];
    const Vec2 tau = model.inverse_dynamics(m.pos(t), m.vel(t), m.acc(t));
    EXPECT_NEAR(s.q1[i], m.pos(t)[0], 1e-10);
    EXPECT_NEAR(s.q2[i], m.pos(t)[1], 1e-10);
    EXPECT_NEAR(s.dq1[i], m.vel(t)[0], 1e-9);
    EXPECT_NEAR(s.dq2[i], m.vel(t)[1], 1e-9);
    EXPECT_NEAR(s.tau1[i], tau[0], 1e-8 * (1.0 + std::abs(tau[0])));
    EXPECT_NEAR(s.tau2[i], tau[1], 1e-8 * (1.0 + std::abs(tau[1])));
  }
}

// Simpson's rule with `intervals` (even) intervals of tau1^2 + tau2^2 along the motion.
double simpson_energy(const RobotModel& model, const PolyMotion& m, double T, int intervals) {
  auto phi = [&](double t) {
    const Vec2 tau = model.inverse_dynamics(m.pos(t), m.vel(t), m.acc(t));
    return tau[0] * tau[0] + tau[1] * tau[1];
  };
  const double dt = T / intervals;
  double sum = phi(0.0) + phi(T);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * phi(i * dt);
  return sum * dt / 3.0;
}

TEST(Transcription, ObjectiveConvergesToTheIntegralOfTheSquaredTorques) {
  // The interpolant is exact on the degree-5 motion, so the only error left is the
  // Lobatto quadrature of the (non-polynomial) integrand. The random motion swings q2 by
  // several radians, so S = 1 is coarse. Measured (1 visit, uneven durations): relative
  // error 4.4e-2 at S = 1, 2.1e-3 at S = 2, 2.2e-5 at S = 4, 1.8e-8 at S = 8 (successive
  // ratios 21, 99, 1178; S=1 -> S=4 about 2000). Asserted: each ratio > 10, S=1 -> S=4 > 1000.
  const RobotParams robot;
  const RobotModel model(robot);
  const PolyMotion m = make_motion(2.5, 5, 31);
  const double reference = simpson_energy(model, m, 2.5, 20000);
  double previous = 0.0;
  std::map<int, double> error;
  for (int S : {1, 2, 4, 8}) {
    const FixedOrderTranscription tr(make_setup(1, S, robot));
    const auto x = load_motion(tr, m, uneven_durations(tr.num_phases(), tr.setup().t_final));
    error[S] = std::abs(tr.objective(x.data()) - reference) / reference;
    std::cout << "S = " << S << ": objective relative error " << error[S] << '\n';
    if (previous > 0.0) {
      EXPECT_LT(error[S], previous / 10.0) << "S = " << S;
    }
    previous = error[S];
  }
  EXPECT_LT(error[4], error[1] / 1000.0);
  EXPECT_LT(error[8], 1e-7);
  EXPECT_GT(reference, 1.0);  // a real motion, not a trivially small integrand
}

TEST(Transcription, ObjectiveIsExactForAPolynomialIntegrandWithQ2Zero) {
  // With q2 = 0 the Coriolis terms vanish (sin q2 = 0, qd2 = 0) and both torques are
  // constant multiples of qdd1, a cubic in t: tau^2 has degree 6, which the Lobatto rule
  // integrates exactly even at S = 1.
  const RobotParams robot;
  const RobotModel model(robot);
  PolyMotion m = make_motion(2.5, 5, 41);
  m.q[1].c = {0.0};
  const double reference = simpson_energy(model, m, 2.5, 20000);
  const FixedOrderTranscription tr(make_setup(2, 1, robot));
  const auto x = load_motion(tr, m, uneven_durations(tr.num_phases(), tr.setup().t_final));
  EXPECT_NEAR(tr.objective(x.data()), reference, 1e-10 * reference);
}

// ---------------------------------------------------------------------------------------
// Derivatives against central finite differences.

std::vector<double> random_point(const FixedOrderTranscription& tr, std::mt19937& rng) {
  std::uniform_real_distribution<double> dur(0.3, 1.2), angle(-2.0, 2.0), speed(-1.5, 1.5), acc(-3.0, 3.0);
  std::vector<double> x(tr.num_variables());
  for (int p = 0; p < tr.num_phases(); ++p) x[tr.duration_index(p)] = dur(rng);
  for (int n = 0; n < tr.num_nodes(); ++n)
    for (int c = 0; c < 4; ++c) x[tr.state_index(n, c)] = c < 2 ? angle(rng) : speed(rng);
  for (int p = 0; p < tr.num_phases(); ++p)
    for (int point = 0; point <= 4 * tr.segments_in(p); ++point)
      for (int c = 0; c < 2; ++c) x[tr.control_index(p, point, c)] = acc(rng);
  return x;
}

// Error measure: |a - b| / (1 + |b|), so 1e-6 is relative for large and absolute for small.
double mixed_error(double a, double b) { return std::abs(a - b) / (1.0 + std::abs(b)); }

double fd_step(double x) { return 1e-6 * std::max(1.0, std::abs(x)); }

std::vector<double> dense_jacobian(const FixedOrderTranscription& tr, const std::vector<double>& x) {
  const auto& pat = tr.jacobian_pattern();
  std::vector<double> values(pat.nonzeros());
  tr.jacobian_values(x.data(), values.data());
  std::vector<double> J(static_cast<std::size_t>(tr.num_constraints()) * tr.num_variables(), 0.0);
  for (int k = 0; k < pat.nonzeros(); ++k) J[pat.rows[k] * tr.num_variables() + pat.cols[k]] += values[k];
  return J;
}

// objective_factor * grad f + J^T lambda, from the analytic first derivatives.
std::vector<double> lagrangian_gradient(const FixedOrderTranscription& tr, const std::vector<double>& x,
                                        double factor, const std::vector<double>& lambda) {
  const int n = tr.num_variables(), m = tr.num_constraints();
  std::vector<double> g(n);
  tr.objective_gradient(x.data(), g.data());
  for (double& v : g) v *= factor;
  const auto J = dense_jacobian(tr, x);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) g[c] += J[r * n + c] * lambda[r];
  return g;
}

struct DerivativeCase {
  int visits, segments;
  RobotParams robot;
  std::vector<int> phase_segments = {};  // a refined mesh: one count per phase
};

TranscriptionSetup derivative_setup(const DerivativeCase& dc) {
  TranscriptionSetup s = make_setup(dc.visits, dc.segments, dc.robot);
  s.phase_segments = dc.phase_segments;
  return s;
}

std::vector<DerivativeCase> derivative_cases() {
  RobotParams asymmetric;
  asymmetric.l1 = 1.3;
  asymmetric.l2 = 0.7;
  asymmetric.m1 = 2.0;
  asymmetric.m2 = 0.6;
  asymmetric.r1 = 0.4;
  asymmetric.r2 = 0.5;
  asymmetric.I1 = 0.2;
  asymmetric.I2 = 0.03;
  // A vertical arm with friction and every limit: gravity brings q1 into the torque,
  // friction the speeds, and the limit rows (torque at nine checks a segment, speed and
  // angle between the nodes) their own derivatives. A wide Coulomb smoothing keeps the
  // finite differences meaningful.
  RobotParams physical = asymmetric;
  physical.gravity = 9.81;
  physical.friction.viscous = {0.3, 0.2};
  physical.friction.coulomb = {0.4, 0.25};
  physical.friction.coulomb_smoothing = 0.7;
  physical.limits.torque = {5.0, 3.0};
  physical.limits.speed = {2.0, 2.5};
  physical.limits.position_lower = {-3.0, -2.5};
  physical.limits.position_upper = {3.0, 2.5};
  RobotParams angle_limit_only;  // joint 1's angle limited: q1 enters the points, no gravity
  angle_limit_only.limits.position_lower = {-1.0, -kNoLimit};
  angle_limit_only.limits.position_upper = {2.0, kNoLimit};
  // Cases 5 and 6 have other segment counts in each phase, as mesh refinement makes them.
  return {{1, 1, RobotParams{}},      {2, 2, RobotParams{}},        {3, 2, asymmetric}, {1, 3, asymmetric},
          {3, 2, asymmetric, {1, 3, 2, 2}}, {2, 1, RobotParams{}, {2, 1, 3}}, {2, 2, physical},
          {1, 2, physical, {1, 3}}, {2, 1, angle_limit_only}};
}

TEST(TranscriptionDerivatives, PatternsHaveNoDuplicatesAndTheHessianIsLowerTriangular) {
  for (const auto& dc : derivative_cases()) {
    const FixedOrderTranscription tr(derivative_setup(dc));
    const auto& J = tr.jacobian_pattern();
    ASSERT_EQ(J.rows.size(), J.cols.size());
    std::set<std::pair<int, int>> seen;
    for (int k = 0; k < J.nonzeros(); ++k) {
      ASSERT_GE(J.rows[k], 0);
      ASSERT_LT(J.rows[k], tr.num_constraints());
      ASSERT_GE(J.cols[k], 0);
      ASSERT_LT(J.cols[k], tr.num_variables());
      EXPECT_TRUE(seen.insert({J.rows[k], J.cols[k]}).second)
          << "duplicate Jacobian entry (" << J.rows[k] << ", " << J.cols[k] << ")";
    }
    const auto& H = tr.hessian_pattern();
    ASSERT_EQ(H.rows.size(), H.cols.size());
    seen.clear();
    for (int k = 0; k < H.nonzeros(); ++k) {
      ASSERT_GE(H.cols[k], 0);
      ASSERT_LT(H.rows[k], tr.num_variables());
      EXPECT_GE(H.rows[k], H.cols[k]) << "Hessian entry above the diagonal";
      EXPECT_TRUE(seen.insert({H.rows[k], H.cols[k]}).second)
          << "duplicate Hessian entry (" << H.rows[k] << ", " << H.cols[k] << ")";
    }
  }
}

TEST(TranscriptionDerivatives, ObjectiveGradientMatchesFiniteDifferences) {
  std::mt19937 rng(2024);
  double worst = 0.0;
  for (const auto& dc : derivative_cases()) {
    const FixedOrderTranscription tr(derivative_setup(dc));
    for (int trial = 0; trial < 3; ++trial) {
      auto x = random_point(tr, rng);
      std::vector<double> grad(tr.num_variables());
      tr.objective_gradient(x.data(), grad.data());
      for (int i = 0; i < tr.num_variables(); ++i) {
        const double xi = x[i], e = fd_step(xi);
        x[i] = xi + e;
        const double fp = tr.objective(x.data());
        x[i] = xi - e;
        const double fm = tr.objective(x.data());
        x[i] = xi;
        const double fd = (fp - fm) / (2.0 * e);
        worst = std::max(worst, mixed_error(grad[i], fd));
        EXPECT_LT(mixed_error(grad[i], fd), 1e-6) << "variable " << i << ": " << grad[i] << " vs " << fd;
      }
    }
  }
  std::cout << "objective gradient, max mixed error vs FD: " << worst << '\n';
}

TEST(TranscriptionDerivatives, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(77);
  double worst = 0.0;
  for (const auto& dc : derivative_cases()) {
    const FixedOrderTranscription tr(derivative_setup(dc));
    const int n = tr.num_variables(), m = tr.num_constraints();
    for (int trial = 0; trial < 3; ++trial) {
      auto x = random_point(tr, rng);
      const auto J = dense_jacobian(tr, x);  // zero outside the pattern
      std::vector<double> gp(m), gm(m);
      for (int i = 0; i < n; ++i) {
        const double xi = x[i], e = fd_step(xi);
        x[i] = xi + e;
        tr.constraints(x.data(), gp.data());
        x[i] = xi - e;
        tr.constraints(x.data(), gm.data());
        x[i] = xi;
        for (int r = 0; r < m; ++r) {
          const double fd = (gp[r] - gm[r]) / (2.0 * e);
          worst = std::max(worst, mixed_error(J[r * n + i], fd));
          EXPECT_LT(mixed_error(J[r * n + i], fd), 1e-6)
              << "row " << r << " column " << i << ": " << J[r * n + i] << " vs " << fd;
        }
      }
    }
  }
  std::cout << "constraint Jacobian, max mixed error vs FD: " << worst << '\n';
}

TEST(TranscriptionDerivatives, HessianOfTheLagrangianMatchesFiniteDifferences) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> mult(-2.0, 2.0), factor_dist(0.1, 3.0);
  double worst = 0.0;
  int case_index = 0;
  for (const auto& dc : derivative_cases()) {
    const FixedOrderTranscription tr(derivative_setup(dc));
    const int n = tr.num_variables(), m = tr.num_constraints();
    for (int trial = 0; trial < 3; ++trial, ++case_index) {
      auto x = random_point(tr, rng);
      // One trial with objective_factor 0 (Ipopt uses it in restoration), the rest random.
      const double factor = case_index % 4 == 1 ? 0.0 : factor_dist(rng);
      std::vector<double> lambda(m);
      for (double& v : lambda) v = mult(rng);

      const auto& pat = tr.hessian_pattern();
      std::vector<double> values(pat.nonzeros());
      tr.hessian_values(x.data(), factor, lambda.data(), values.data());
      std::vector<double> H(static_cast<std::size_t>(n) * n, 0.0);  // lower triangle
      for (int k = 0; k < pat.nonzeros(); ++k) H[pat.rows[k] * n + pat.cols[k]] += values[k];

      std::vector<double> fd(static_cast<std::size_t>(n) * n);
      for (int i = 0; i < n; ++i) {
        const double xi = x[i], e = fd_step(xi);
        x[i] = xi + e;
        const auto gp = lagrangian_gradient(tr, x, factor, lambda);
        x[i] = xi - e;
        const auto gm = lagrangian_gradient(tr, x, factor, lambda);
        x[i] = xi;
        for (int r = 0; r < n; ++r) fd[r * n + i] = (gp[r] - gm[r]) / (2.0 * e);  // d grad_r / d x_i
      }
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c <= r; ++c) {
          const double sym = 0.5 * (fd[r * n + c] + fd[c * n + r]);
          worst = std::max(worst, mixed_error(H[r * n + c], sym));
          EXPECT_LT(mixed_error(H[r * n + c], sym), 1e-6)
              << "(" << r << ", " << c << "), factor " << factor << ": " << H[r * n + c] << " vs " << sym;
        }
      }
    }
  }
  std::cout << "Lagrangian Hessian, max mixed error vs FD: " << worst << '\n';
}

// ---------------------------------------------------------------------------------------
// Order of convergence on x' = lambda x, x(0) = 1, on [0, 1].

double gl5_linear_ode_end_error(double lambda, int segments) {
  const double h = 1.0 / segments;
  double x = 1.0;
  for (int k = 0; k < segments; ++k) {
    // With f = lambda x every term of D_i is linear in (x_k, x_c, x_k1):
    // D_i = sum_j alpha_ij x_j, alpha_ij = C_ij + h lambda E_ij + h Ec lambda (A_ij + h lambda B_ij).
    double alpha[2][3];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 3; ++j)
        alpha[i][j] = gl5::kDefect[i].C[j] + h * lambda * gl5::kDefect[i].E[j] +
                      h * gl5::kDefectCollocationWeight * lambda *
                          (gl5::kInterpolation[i].A[j] + h * lambda * gl5::kInterpolation[i].B[j]);
    // Solve for (x_c, x_k1) given x_k.
    const double a = alpha[0][1], b = alpha[0][2], c = alpha[1][1], d = alpha[1][2];
    const double r0 = -alpha[0][0] * x, r1 = -alpha[1][0] * x;
    const double det = a * d - b * c;
    x = (a * r1 - c * r0) / det;
  }
  return std::abs(x - std::exp(lambda));
}

TEST(GaussLobatto, LinearOdeConvergesWithOrderEight) {
  // Measured with lambda = -1: end errors 1.49e-8 (N=1), 5.70e-11 (N=2), 2.21e-12 (N=3),
  // 2.22e-13 (N=4); observed order 8.0 (the node values superconverge; beyond N = 6 the
  // error is at round-off). We assert order >= 7.5 on N = 1, 2, 4.
  const double lambda = -1.0;
  const double e1 = gl5_linear_ode_end_error(lambda, 1);
  const double e2 = gl5_linear_ode_end_error(lambda, 2);
  const double e4 = gl5_linear_ode_end_error(lambda, 4);
  const double order12 = std::log2(e1 / e2), order24 = std::log2(e2 / e4);
  std::cout << "GL5 on x' = -x: errors " << e1 << ", " << e2 << ", " << e4 << "; orders " << order12 << ", "
            << order24 << '\n';
  EXPECT_GT(order12, 7.5);
  EXPECT_GT(order24, 7.5);
  EXPECT_LT(e1, 1e-7);  // and the constant is small: not just a slope, a good method
  // A faster mode with more segments, to stay above round-off: lambda = -8 on N = 4, 8, 16.
  const double f4 = gl5_linear_ode_end_error(-8.0, 4), f8 = gl5_linear_ode_end_error(-8.0, 8),
               f16 = gl5_linear_ode_end_error(-8.0, 16);
  std::cout << "GL5 on x' = -8x: errors " << f4 << ", " << f8 << ", " << f16 << "; orders " << std::log2(f4 / f8)
            << ", " << std::log2(f8 / f16) << '\n';
  EXPECT_GT(std::log2(f4 / f8), 7.0);
  EXPECT_GT(std::log2(f8 / f16), 7.0);
}

}  // namespace
}  // namespace multigoal
