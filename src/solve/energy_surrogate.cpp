#include "solve/energy_surrogate.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <new>
#include <numeric>
#include <stdexcept>

#include "base/input_error.hpp"
#include "base/number_format.hpp"
#include "model/torque_effort.hpp"

namespace multigoal {

namespace {

// Gauss-Legendre nodes and weights mapped to [0, 1]: Newton's method on the Legendre
// polynomial from the Chebyshev guess, which converges to machine precision in a few
// steps for the small counts used here.
struct Quadrature {
  std::vector<double> node, weight;
};

Quadrature gauss_legendre(int n) {
  Quadrature q;
  for (int i = 0; i < n; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int step = 0; step < 100; ++step) {
      double p0 = 1.0, p1 = x;  // P_0, P_1; recurrence up to P_n
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / derivative;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    q.node.push_back(0.5 * (1.0 - x));
    q.weight.push_back(1.0 / ((1.0 - x * x) * derivative * derivative));  // 2/(...) halved for [0, 1]
  }
  return q;
}

// Rules for 1..16 points, built once (thread-safe static initialisation).
const Quadrature& quadrature(int n) {
  static const std::vector<Quadrature> rules = [] {
    std::vector<Quadrature> all(17);
    for (int k = 1; k <= 16; ++k) all[k] = gauss_legendre(k);
    return all;
  }();
  return rules[n];
}

// Solves the symmetric tridiagonal system with diagonal `diag` and off-diagonal `off`
// (off[i] couples i and i + 1) by the Thomas algorithm; the spline's system is
// diagonally dominant, so no pivoting is needed.
std::vector<double> solve_tridiagonal(const std::vector<double>& diag, const std::vector<double>& off,
                                      std::vector<double> rhs) {
  const std::size_t n = diag.size();
  std::vector<double> pivot(diag);
  for (std::size_t i = 1; i < n; ++i) {
    const double w = off[i - 1] / pivot[i - 1];
    pivot[i] -= w * off[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  rhs[n - 1] /= pivot[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) rhs[i] = (rhs[i] - off[i] * rhs[i + 1]) / pivot[i];
  return rhs;
}

}  // namespace

const OptionTable<SurrogateOptions>& surrogate_option_table() {
  using namespace option_range;
  using O = SurrogateOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("min_phase_duration", "--min-phase", &O::min_phase_duration, above(0),
                  "Shortest time between two visits [s], below t_final / phases")
          .number("quadrature_points", "--quadrature-points", &O::quadrature_points, closed(1, 16),
                  "Gauss-Legendre points per phase")
          .number("max_evaluations", "--max-evaluations", &O::max_evaluations, closed(2, 10000000),
                  "Energy evaluations NLopt may spend per order")
          .number("relative_tolerance", "--surrogate-tol", &O::relative_tolerance, open(0, 1),
                  "NLopt's relative tolerance on the energy (ftol_rel)")
          .number("time_limit_s", "--surrogate-time-limit", &O::time_limit_s, at_least(0),
                  "NLopt's limit per order [s]", "none");
  return table;
}

void SurrogateOptions::validate() const { surrogate_option_table().validate(*this); }

void SurrogateOptions::validate(const Instance& instance) const {
  validate();
  check_min_phase_duration(instance, min_phase_duration);
}

nlohmann::json SurrogateOptions::to_json() const { return surrogate_option_table().to_json(*this); }

std::vector<Vec2> surrogate_joint_points(const Instance& instance, const std::vector<int>& order) {
  check_visit_order(instance, order);
  const RobotModel robot(instance.robot);
  std::vector<Vec2> points;
  auto add = [&](const Vec2& p, const char* what) {
    // The transcription's initial guess takes the same configurations.
    const std::optional<Vec2> q = points.empty() ? std::optional<Vec2>(start_configuration(instance))
                                                 : robot.next_configuration(p, instance.elbow, points.back());
    if (!q) throw InputError(std::string(what) + " is out of reach of the arm");  // a validated instance never is
    points.push_back(*q);
  };
  add(instance.start, "start");
  for (int id : order) add(instance.waypoints[instance.index_of(id)].p, "a waypoint");
  add(instance.goal, "goal");
  return points;
}

namespace {

void check_inheritance_fits(const std::vector<int>& parent, const std::vector<double>& parent_durations,
                            const std::vector<int>& child) {
  if (parent_durations.size() != parent.size() + 1 || child.size() != parent.size())
    throw std::invalid_argument("inherited_durations: the orders and durations do not fit");
}

}  // namespace

std::vector<double> inherited_durations(const Instance& instance, const std::vector<int>& parent,
                                        const std::vector<double>& parent_durations,
                                        const std::vector<int>& child) {
  check_inheritance_fits(parent, parent_durations, child);
  return inherited_durations(surrogate_joint_points(instance, child), parent, parent_durations, child);
}

std::vector<double> inherited_durations(const std::vector<Vec2>& q, const std::vector<int>& parent,
                                        const std::vector<double>& parent_durations,
                                        const std::vector<int>& child) {
  check_inheritance_fits(parent, parent_durations, child);
  if (q.size() != child.size() + 2) throw std::invalid_argument("inherited_durations: one joint point per stop");
  // A phase is the hop between two consecutive stops, start and goal included; it keeps
  // its duration when the parent made the same hop (either way round).
  constexpr int kStart = std::numeric_limits<int>::min(), kGoal = std::numeric_limits<int>::max();
  auto stop = [](const std::vector<int>& order, std::size_t k) {
    return k == 0 ? kStart : k > order.size() ? kGoal : order[k - 1];
  };
  auto hop = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  std::map<std::pair<int, int>, double> parent_hops;
  for (std::size_t p = 0; p < parent_durations.size(); ++p)
    parent_hops.emplace(hop(stop(parent, p), stop(parent, p + 1)), parent_durations[p]);
  std::vector<double> out(child.size() + 1, 0.0);
  std::vector<std::size_t> fresh;
  double kept = 0.0;
  for (std::size_t p = 0; p < out.size(); ++p) {
    auto it = parent_hops.find(hop(stop(child, p), stop(child, p + 1)));
    if (it == parent_hops.end()) fresh.push_back(p);
    else kept += out[p] = it->second;
  }
  if (fresh.empty()) return out;
  // The new hops share the time the parent's lost hops had, by the square root of their
  // joint-space length: the split that minimises sum d^2 / T^3, the effort of rest-to-rest
  // moves over distances d.
  const double total = std::accumulate(parent_durations.begin(), parent_durations.end(), 0.0);
  std::vector<double> weight(fresh.size());
  double weights = 0.0;
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    const std::size_t p = fresh[k];
    weights += weight[k] = std::sqrt(std::hypot(q[p + 1][0] - q[p][0], q[p + 1][1] - q[p][1])) + 1e-6;
  }
  const double share = std::max(total - kept, 1e-6 * total);
  for (std::size_t k = 0; k < fresh.size(); ++k) out[fresh[k]] = share * weight[k] / weights;
  return out;
}

// Knots t_0 < ... < t_n-1 with h_p = t_p+1 - t_p; per joint the values y_i and the
// second derivatives m_i solve A m = r with A_ii = (h_i-1 + h_i)/3, A_i,i+1 = h_i/6,
// r_i = D_i/h_i - D_i-1/h_i-1 (D_i = y_i+1 - y_i; absent terms are zero), which is the
// clamped spline of ClampedCubicSpline. On phase p with u in [0, 1], A = 1 - u, B = u:
//   q   = A y_p + B y_p+1 + h^2/6 (alpha m_p + beta m_p+1),  alpha = A^3 - A, beta = B^3 - B
//   qd  = D_p/h + h/6 (gamma m_p + delta m_p+1),             gamma = 1 - 3A^2, delta = 3B^2 - 1
//   qdd = A m_p + B m_p+1
// E = sum_p h_p sum_g w_g phi(q2, qd, qdd). The gradient: dE/dh_k at fixed m, plus the
// adjoint term lambda^T (dr/dh_k - dA/dh_k m) with A lambda = dE/dm (A is symmetric).
double surrogate_curve_energy(const RobotModel& robot, const std::vector<Vec2>& joint_points,
                              const std::vector<double>& durations, int quadrature_points,
                              std::vector<double>* gradient, const SplineEnds& ends,
                              std::vector<double>* phase_energies, std::vector<Vec2>* knot_velocities) {
  const std::size_t n = joint_points.size();
  if (n < 2 || durations.size() != n - 1) throw std::invalid_argument("surrogate_curve_energy: need n >= 2 points and n - 1 durations");
  if (quadrature_points < 1 || quadrature_points > 16) throw std::invalid_argument("surrogate_curve_energy: quadrature_points in [1, 16]");
  const std::vector<double>& h = durations;

  std::vector<double> diag(n, 0.0), off(n - 1, 0.0);
  for (std::size_t p = 0; p + 1 < n; ++p) {
    diag[p] += h[p] / 3.0;
    diag[p + 1] += h[p] / 3.0;
    off[p] = h[p] / 6.0;
  }
  std::vector<double> m[2];  // the moments (knot second derivatives) per joint
  for (int j = 0; j < 2; ++j) {
    std::vector<double> r(n, 0.0);
    for (std::size_t p = 0; p + 1 < n; ++p) {
      const double s = (joint_points[p + 1][j] - joint_points[p][j]) / h[p];
      r[p] += s;
      r[p + 1] -= s;
    }
    // The end conditions h/3 m_0 + h/6 m_1 = D_0/h_0 - v_first and its mirror.
    r[0] -= ends.first_velocity[j];
    r[n - 1] += ends.last_velocity[j];
    m[j] = solve_tridiagonal(diag, off, r);
  }
  if (knot_velocities) {
    knot_velocities->assign(n, Vec2{0.0, 0.0});
    for (std::size_t p = 0; p + 1 < n; ++p)
      for (int j = 0; j < 2; ++j) {
        const double slope = (joint_points[p + 1][j] - joint_points[p][j]) / h[p];
        (*knot_velocities)[p][j] = slope - h[p] / 6.0 * (2.0 * m[j][p] + m[j][p + 1]);
        if (p + 2 == n) (*knot_velocities)[p + 1][j] = slope + h[p] / 6.0 * (m[j][p] + 2.0 * m[j][p + 1]);
      }
  }
  if (phase_energies) phase_energies->assign(n - 1, 0.0);

  const Quadrature& rule = quadrature(quadrature_points);
  std::vector<double> direct(n - 1, 0.0), dE_dm[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  double energy = 0.0;
  for (std::size_t p = 0; p + 1 < n; ++p) {
    const double hp = h[p];
    for (int g = 0; g < quadrature_points; ++g) {
      const double u = rule.node[g], w = rule.weight[g];
      const double A = 1.0 - u, B = u;
      const double alpha = A * A * A - A, beta = B * B * B - B, gamma = 1.0 - 3.0 * A * A, delta = 3.0 * B * B - 1.0;
      double q[2], qd[2], qdd[2];
      for (int j = 0; j < 2; ++j) {
        const double y0 = joint_points[p][j], y1 = joint_points[p + 1][j];
        q[j] = A * y0 + B * y1 + hp * hp / 6.0 * (alpha * m[j][p] + beta * m[j][p + 1]);
        qd[j] = (y1 - y0) / hp + hp / 6.0 * (gamma * m[j][p] + delta * m[j][p + 1]);
        qdd[j] = A * m[j][p] + B * m[j][p + 1];
      }
      JointPoint y;
      y << q[0], q[1], qd[0], qd[1], qdd[0], qdd[1];
      const EffortDerivatives phi = torque_effort(robot, y, false);
      energy += hp * w * phi.value;
      if (phase_energies) (*phase_energies)[p] += hp * w * phi.value;
      if (!gradient) continue;
      direct[p] += w * phi.value;
      for (int j = 0; j < 2; ++j) {
        const double dq = phi.gradient(j), dqd = phi.gradient(2 + j), dqdd = phi.gradient(4 + j);
        const double y0 = joint_points[p][j], y1 = joint_points[p + 1][j];
        direct[p] += hp * w *
                     (dq * hp / 3.0 * (alpha * m[j][p] + beta * m[j][p + 1]) +
                      dqd * (-(y1 - y0) / (hp * hp) + (gamma * m[j][p] + delta * m[j][p + 1]) / 6.0));
        dE_dm[j][p] += hp * w * (dq * hp * hp * alpha / 6.0 + dqd * hp * gamma / 6.0 + dqdd * A);
        dE_dm[j][p + 1] += hp * w * (dq * hp * hp * beta / 6.0 + dqd * hp * delta / 6.0 + dqdd * B);
      }
    }
  }
  if (gradient) {
    gradient->assign(n - 1, 0.0);
    for (int j = 0; j < 2; ++j) {
      const std::vector<double> lambda = solve_tridiagonal(diag, off, dE_dm[j]);
      for (std::size_t p = 0; p + 1 < n; ++p) {
        const double s = (joint_points[p + 1][j] - joint_points[p][j]) / (h[p] * h[p]);  // -dr_p/dh_p
        (*gradient)[p] += lambda[p] * (-s - m[j][p] / 3.0 - m[j][p + 1] / 6.0) +
                          lambda[p + 1] * (s - m[j][p + 1] / 3.0 - m[j][p] / 6.0);
      }
    }
    for (std::size_t p = 0; p + 1 < n; ++p) (*gradient)[p] += direct[p];
  }
  return energy;
}

namespace {

struct ObjectiveData {
  const RobotModel* robot = nullptr;
  const std::vector<Vec2>* points = nullptr;
  int quadrature_points = 0;
  int evaluations = 0;
  std::vector<double> durations, gradient;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<ObjectiveData*>(data);
  d->durations.assign(x, x + n);
  ++d->evaluations;
  const double e = surrogate_curve_energy(*d->robot, *d->points, d->durations, d->quadrature_points,
                                          grad ? &d->gradient : nullptr);
  if (grad) std::copy(d->gradient.begin(), d->gradient.end(), grad);
  return e;
}

// The durations as a softmax of free variables z: h_p = h_min + spare w_p, w = softmax(z),
// spare = t_final - (N + 1) h_min. Every z gives durations that sum to t_final and stay
// above h_min, so the problem is unconstrained in z and L-BFGS solves it in O(N) work
// per iteration. SLSQP on the durations with the sum as an equality did the same with a
// dense quasi-Newton matrix: 7x slower at 18 waypoints, 130x at 100 (tests/benchmarks).
// With g = dE/dh: dE/dz_k = spare w_k (g_k - sum_p w_p g_p).
struct SoftmaxObjective {
  ObjectiveData* energy = nullptr;
  double min_duration = 0.0, spare = 0.0;
  // NLopt's L-BFGS may overrun maxeval inside a line search: the budget is kept here.
  nlopt_opt opt = nullptr;
  int budget = 0;
  bool out_of_budget = false;
  std::vector<double> h, g;
};

void softmax_durations(const SoftmaxObjective& d, const double* z, unsigned n, std::vector<double>& h) {
  const double top = *std::max_element(z, z + n);
  double sum = 0.0;
  h.resize(n);
  for (unsigned i = 0; i < n; ++i) sum += (h[i] = std::exp(z[i] - top));
  for (unsigned i = 0; i < n; ++i) h[i] = d.min_duration + d.spare * (h[i] / sum);
}

double softmax_objective(unsigned n, const double* z, double* grad, void* data) {
  auto* d = static_cast<SoftmaxObjective*>(data);
  if (d->energy->evaluations >= d->budget) {
    d->out_of_budget = true;
    nlopt_force_stop(d->opt);
    return HUGE_VAL;
  }
  softmax_durations(*d, z, n, d->h);
  d->g.resize(n);
  const double e = objective(n, d->h.data(), grad ? d->g.data() : nullptr, d->energy);
  if (grad) {
    double mean = 0.0;  // sum_p w_p g_p
    for (unsigned i = 0; i < n; ++i) mean += d->g[i] * (d->h[i] - d->min_duration) / d->spare;
    for (unsigned i = 0; i < n; ++i) grad[i] = (d->h[i] - d->min_duration) * (d->g[i] - mean);
  }
  return e;
}

const char* nlopt_result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval_reached";
    case NLOPT_FTOL_REACHED: return "ftol_reached";
    case NLOPT_XTOL_REACHED: return "xtol_reached";
    case NLOPT_MAXEVAL_REACHED: return "maxeval_reached";
    case NLOPT_MAXTIME_REACHED: return "maxtime_reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid_args";
    case NLOPT_OUT_OF_MEMORY: return "out_of_memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff_limited";
    case NLOPT_FORCED_STOP: return "forced_stop";
    default: return "unknown";
  }
}

Status status_of(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED: return Status::Optimal;
    case NLOPT_ROUNDOFF_LIMITED: return Status::Acceptable;
    case NLOPT_MAXEVAL_REACHED: return Status::IterationLimit;
    case NLOPT_MAXTIME_REACHED: return Status::TimeLimit;
    default: return Status::NumericalFailure;
  }
}

}  // namespace

SurrogateEstimate estimate_energy(const Instance& instance, const std::vector<int>& order,
                                  const SurrogateOptions& options, const std::vector<double>& initial_durations) {
  const auto began = std::chrono::steady_clock::now();
  options.validate(instance);
  const std::vector<Vec2> points = surrogate_joint_points(instance, order);
  const RobotModel robot(instance.robot);
  const unsigned phases = static_cast<unsigned>(points.size() - 1);
  double t_final = instance.t_final;

  ObjectiveData data;
  data.robot = &robot;
  data.points = &points;
  data.quadrature_points = options.quadrature_points;
  std::vector<double> x(phases, t_final / phases);
  const std::vector<double> uniform = x;
  const double uniform_energy = objective(phases, uniform.data(), nullptr, &data);

  SoftmaxObjective softmax;
  softmax.energy = &data;
  softmax.min_duration = options.min_phase_duration;
  softmax.spare = t_final - phases * options.min_phase_duration;
  std::vector<double> z(phases, 0.0);  // uniform durations
  std::vector<double> start = uniform;
  double start_energy = uniform_energy;
  if (!initial_durations.empty()) {
    if (initial_durations.size() != phases)
      throw InputError("surrogate: " + std::to_string(initial_durations.size()) + " initial durations for " +
                       std::to_string(phases) + " phases");
    // Rescaled to sum to t_final; the softmax needs every duration above the least, so
    // one at or below it starts just above it.
    const double sum = std::accumulate(initial_durations.begin(), initial_durations.end(), 0.0);
    if (!(sum > 0.0) || !std::isfinite(sum))
      throw InputError("surrogate: the initial durations must be positive and finite");
    const double floor = 1e-9 * softmax.spare;
    std::vector<double> w(phases);
    double wsum = 0.0;
    for (unsigned p = 0; p < phases; ++p) {
      if (!(initial_durations[p] > 0.0)) throw InputError("surrogate: the initial durations must be positive");
      wsum += (w[p] = std::max(initial_durations[p] * t_final / sum - options.min_phase_duration, floor));
    }
    for (unsigned p = 0; p < phases; ++p) z[p] = std::log(w[p] / wsum);
    softmax_durations(softmax, z.data(), phases, start);
    start_energy = objective(phases, start.data(), nullptr, &data);
  }
  nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, phases);
  if (!opt) throw std::bad_alloc();
  softmax.opt = opt;
  softmax.budget = options.max_evaluations - 1;  // the final evaluation below is the last
  nlopt_set_min_objective(opt, softmax_objective, &softmax);
  nlopt_set_ftol_rel(opt, options.relative_tolerance);
  nlopt_set_maxeval(opt, options.max_evaluations - 2);  // the uniform and the final evaluation
  if (options.time_limit_s > 0) nlopt_set_maxtime(opt, options.time_limit_s);
  double reported = 0.0;  // NLopt's value at z; the energy is evaluated again below
  nlopt_result result = nlopt_optimize(opt, z.data(), &reported);
  nlopt_destroy(opt);
  if (softmax.out_of_budget) result = NLOPT_MAXEVAL_REACHED;
  softmax_durations(softmax, z.data(), phases, x);

  SurrogateEstimate estimate;
  estimate.nlopt_result = nlopt_result_name(result);
  estimate.status = status_of(result);
  estimate.uniform_energy = uniform_energy;
  // Evaluate the returned point again: what NLopt reports need not be the energy at x
  // after a failure, and the sum is restored exactly so passage times end at t_final.
  const double sum = std::accumulate(x.begin(), x.end(), 0.0);
  const bool usable = std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v) && v > 0.0; }) &&
                      std::abs(sum - t_final) < 1e-6 * t_final;
  double energy = std::numeric_limits<double>::quiet_NaN();
  if (usable) {
    for (double& v : x) v *= t_final / sum;
    energy = objective(phases, x.data(), nullptr, &data);
  }
  if (!(energy <= start_energy)) {  // also when NaN: fall back to the starting point
    if (std::isfinite(start_energy)) {
      x = start;
      energy = start_energy;
    }
  }
  if (!std::isfinite(energy)) estimate.status = Status::NumericalFailure;
  estimate.energy = energy;
  estimate.durations = x;
  double t = 0.0;
  for (unsigned p = 0; p + 1 < phases; ++p) estimate.passage_times.push_back(t += x[p]);
  estimate.evaluations = data.evaluations;
  estimate.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return estimate;
}

namespace {

// Ranks 1..n of the values, ties sharing the average of their ranks.
std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> index(v.size());
  std::iota(index.begin(), index.end(), 0);
  std::sort(index.begin(), index.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < index.size();) {
    std::size_t j = i;
    while (j + 1 < index.size() && v[index[j + 1]] == v[index[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) rank[index[k]] = 0.5 * (i + j) + 1.0;
    i = j + 1;
  }
  return rank;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : std::numeric_limits<double>::quiet_NaN();
}

int sign(double v) { return (v > 0) - (v < 0); }

}  // namespace

RankAgreement rank_agreement(const std::vector<double>& predicted, const std::vector<double>& actual,
                             const std::vector<int>& top_k_sizes) {
  if (predicted.size() != actual.size() || predicted.size() < 2)
    throw std::invalid_argument("rank_agreement: need two lists of the same size >= 2");
  const std::size_t n = predicted.size();
  RankAgreement out;
  out.items = static_cast<int>(n);
  out.spearman = pearson(average_ranks(predicted), average_ranks(actual));

  // O(n^2) over pairs: studies hold at most a few hundred orders.
  double concordant = 0.0, discordant = 0.0, tied_predicted = 0.0, tied_actual = 0.0, correct = 0.0, judged = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const int sp = sign(predicted[i] - predicted[j]), sa = sign(actual[i] - actual[j]);
      if (sp == 0) tied_predicted += 1.0;
      if (sa == 0) tied_actual += 1.0;
      if (sp * sa > 0) concordant += 1.0;
      if (sp * sa < 0) discordant += 1.0;
      if (sa != 0) {
        judged += 1.0;
        correct += sp == sa ? 1.0 : sp == 0 ? 0.5 : 0.0;
      }
    }
  const double pairs = 0.5 * n * (n - 1.0);
  const double denominator = std::sqrt((pairs - tied_predicted) * (pairs - tied_actual));
  out.kendall_tau = denominator > 0 ? (concordant - discordant) / denominator : std::numeric_limits<double>::quiet_NaN();
  out.pairs_ordered_correctly = judged > 0 ? correct / judged : std::numeric_limits<double>::quiet_NaN();

  const std::size_t best = std::min_element(actual.begin(), actual.end()) - actual.begin();
  // Items predicted strictly better than the actual best: it is in the top k when fewer
  // than k are (a tie with it is counted in its favour).
  const int ahead = static_cast<int>(std::count_if(predicted.begin(), predicted.end(),
                                                   [&](double v) { return v < predicted[best]; }));
  out.top_k_sizes = top_k_sizes;
  for (int k : top_k_sizes) out.best_in_top_k.push_back(ahead < k);
  return out;
}

}  // namespace multigoal
