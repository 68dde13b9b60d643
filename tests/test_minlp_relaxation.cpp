// The MINLP relaxation (minlp/assignment_relaxation): with every b fixed it is the
// fixed-order NLP; its derivatives match central finite differences; with b free it
// solves, and the assignment constraints hold at its solution.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "minlp/assignment_relaxation.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {
namespace {

Instance small_instance(const std::vector<Vec2>& waypoints, double t_final = 2.0) {
  Instance in;
  in.name = "small";
  in.start = {1.0843, 0.459365};
  in.goal = {0.637747, 0.174476};
  in.elbow = Elbow::Down;
  in.t_final = t_final;
  // Ids deliberately not 1..N and not in ascending order in the list.
  int id = 10 * static_cast<int>(waypoints.size());
  for (const Vec2& p : waypoints) {
    in.waypoints.push_back({id, p});
    id -= 7;
  }
  return in;
}

// Waypoints in the first quadrant of the annulus 0.5 <= r <= 1.6, well inside reach.
Instance random_instance(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> r(0.5, 1.6), a(0.1, 1.4);
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) {
    const double rr = r(rng), aa = a(rng);
    pts.push_back({rr * std::cos(aa), rr * std::sin(aa)});
  }
  return small_instance(pts);
}

std::vector<int> sorted_ids(const Instance& in) {
  std::vector<int> ids;
  for (const auto& w : in.waypoints) ids.push_back(w.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

double fixed_order_energy(const Instance& in, const std::vector<int>& order, int segments = 3) {
  FixedOrderOptions o;
  o.segments = segments;
  o.samples = 2;
  o.mesh.refine = false;  // the relaxation's own uniform mesh
  const Result r = solve_fixed_order(in, order, o);
  return has_solution(r.status) ? r.energy : std::numeric_limits<double>::infinity();
}

// Max |g - bound| over the assignment rows, and the largest distance of b outside [0, 1].
double assignment_violation(const AssignmentRelaxation& relax, const std::vector<double>& x) {
  const Eigen::MatrixXd b = relax.assignment(x.data());
  double v = 0.0;
  for (int k = 0; k < b.rows(); ++k) v = std::max(v, std::abs(b.row(k).sum() - 1.0));
  for (int j = 0; j < b.cols(); ++j) v = std::max(v, std::abs(b.col(j).sum() - 1.0));
  v = std::max(v, std::max(-b.minCoeff(), b.maxCoeff() - 1.0));
  return v;
}

// ---------------------------------------------------------------------------------------

TEST(AssignmentRelaxation, LayoutAndHelpers) {
  const Instance in = random_instance(4, 3);
  const AssignmentRelaxation relax(in, RelaxationSetup{});
  const auto& tr = relax.transcription();
  EXPECT_EQ(relax.num_variables(), tr.num_variables() + 16);
  EXPECT_EQ(relax.num_constraints(), tr.num_constraints() + 8);
  EXPECT_EQ(relax.jacobian_pattern().nonzeros(), tr.jacobian_pattern().nonzeros() + 4 * 2 * 4 + 2 * 16);
  EXPECT_EQ(relax.hessian_pattern().nonzeros(), tr.hessian_pattern().nonzeros());

  const std::vector<int> order = {sorted_ids(in)[2], sorted_ids(in)[0], sorted_ids(in)[3], sorted_ids(in)[1]};
  const std::vector<double> xp = relax.initial_point_for_order(order, AssignmentStart::Permutation);
  EXPECT_TRUE(relax.is_integral(xp.data()));
  ASSERT_TRUE(relax.order(xp.data()).has_value());
  EXPECT_EQ(*relax.order(xp.data()), order);
  EXPECT_EQ(assignment_violation(relax, xp), 0.0);
  // The waypoint rows at the initial guess of an order are those of that order's own
  // transcription (both guesses come from the same code).
  {
    TranscriptionSetup s = tr.setup();
    s.visit_points.clear();
    for (int id : order) s.visit_points.push_back(in.waypoints[in.index_of(id)].p);
    const FixedOrderTranscription own(s);
    std::vector<double> g(relax.num_constraints()), g_own(own.num_constraints());
    relax.constraints(xp.data(), g.data());
    own.constraints(xp.data(), g_own.data());
    for (int i = 0; i < own.num_constraints(); ++i) EXPECT_NEAR(g[i], g_own[i], 1e-12) << "row " << i;
  }

  const std::vector<double> xu = relax.initial_point_for_order(order, AssignmentStart::Uniform);
  EXPECT_FALSE(relax.is_integral(xu.data()));
  EXPECT_FALSE(relax.order(xu.data()).has_value());
  EXPECT_LT(assignment_violation(relax, xu), 1e-15);
  const auto f = relax.most_fractional(xu.data());
  EXPECT_EQ(f.visit, 0);
  EXPECT_EQ(f.waypoint, 0);
  EXPECT_DOUBLE_EQ(f.value, 0.25);

  std::vector<double> x = xp;
  x[relax.b_index(1, 2)] = 0.45;
  x[relax.b_index(3, 0)] = 0.7;
  EXPECT_FALSE(relax.is_integral(x.data()));
  EXPECT_TRUE(relax.is_integral(x.data(), 0.6));
  const auto g = relax.most_fractional(x.data());
  EXPECT_EQ(g.visit, 1);
  EXPECT_EQ(g.waypoint, 2);

  // Fixings set the bounds; bad ones are refused.
  AssignmentRelaxation fixed(in, RelaxationSetup{}, {{1, 2, 1.0}, {0, 3, 0.0}});
  std::vector<double> xl, xu_, gl, gu;
  fixed.bounds(xl, xu_, gl, gu);
  EXPECT_EQ(xl[fixed.b_index(1, 2)], 1.0);
  EXPECT_EQ(xu_[fixed.b_index(1, 2)], 1.0);
  EXPECT_EQ(xl[fixed.b_index(0, 3)], 0.0);
  EXPECT_EQ(xu_[fixed.b_index(0, 3)], 0.0);
  EXPECT_EQ(xl[fixed.b_index(0, 0)], 0.0);
  EXPECT_EQ(xu_[fixed.b_index(0, 0)], 1.0);
  EXPECT_EQ(gl[fixed.visit_row(2)], 1.0);
  EXPECT_EQ(gu[fixed.waypoint_assignment_row(3)], 1.0);
  EXPECT_EQ(fixed.initial_point()[fixed.b_index(1, 2)], 1.0);
  EXPECT_THROW(fixed.set_fixings({{4, 0, 1.0}}), InputError);
  EXPECT_THROW(fixed.set_fixings({{0, 0, 0.5}}), InputError);
  EXPECT_THROW(AssignmentRelaxation::fixings_for_order(in, {1, 2, 3, 4}), InputError);
}

// ---------------------------------------------------------------------------------------
// Derivatives against central finite differences, at random points with random b.

TEST(AssignmentRelaxation, DerivativesMatchFiniteDifferences) {
  const Instance in = random_instance(3, 5);
  RelaxationSetup rs;
  rs.segments = 2;
  const AssignmentRelaxation relax(in, rs);
  const int n = relax.num_variables(), m = relax.num_constraints();
  const auto& tr = relax.transcription();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);

  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> x(n);
    for (int i = 0; i < n; ++i) x[i] = u(rng);
    for (int p = 0; p < tr.num_phases(); ++p) x[tr.duration_index(p)] = 0.2 + 0.6 * pos(rng);
    for (int i = relax.assignment_begin(); i < n; ++i) x[i] = pos(rng);
    std::vector<double> lambda(m);
    for (double& l : lambda) l = u(rng);
    const double sigma = 0.5 + pos(rng);

    std::vector<double> grad(n);
    relax.objective_gradient(x.data(), grad.data());
    // Dense Jacobian and Hessian from the patterns (duplicates summed, as Ipopt does).
    const auto& jp = relax.jacobian_pattern();
    std::vector<double> jv(jp.nonzeros());
    relax.jacobian_values(x.data(), jv.data());
    std::vector<double> J(static_cast<std::size_t>(m) * n, 0.0);
    for (int e = 0; e < jp.nonzeros(); ++e) J[static_cast<std::size_t>(jp.rows[e]) * n + jp.cols[e]] += jv[e];
    const auto& hp = relax.hessian_pattern();
    std::vector<double> hv(hp.nonzeros());
    relax.hessian_values(x.data(), sigma, lambda.data(), hv.data());
    std::vector<double> H(static_cast<std::size_t>(n) * n, 0.0);
    for (int e = 0; e < hp.nonzeros(); ++e) {
      ASSERT_GE(hp.rows[e], hp.cols[e]);
      H[static_cast<std::size_t>(hp.rows[e]) * n + hp.cols[e]] += hv[e];
      if (hp.rows[e] != hp.cols[e]) H[static_cast<std::size_t>(hp.cols[e]) * n + hp.rows[e]] += hv[e];
    }

    auto lagrangian_gradient = [&](const std::vector<double>& xx) {
      std::vector<double> g(n), vals(jp.nonzeros());
      relax.objective_gradient(xx.data(), g.data());
      for (double& v : g) v *= sigma;
      relax.jacobian_values(xx.data(), vals.data());
      for (int e = 0; e < jp.nonzeros(); ++e) g[jp.cols[e]] += lambda[jp.rows[e]] * vals[e];
      return g;
    };

    const double step = 1e-6;
    int bad_grad = 0, bad_jac = 0, bad_hess = 0;
    double worst_grad = 0.0, worst_jac = 0.0, worst_hess = 0.0;
    for (int i = 0; i < n; ++i) {
      std::vector<double> xp = x, xm = x;
      xp[i] += step;
      xm[i] -= step;
      const double fd = (relax.objective(xp.data()) - relax.objective(xm.data())) / (2 * step);
      const double eg = std::abs(fd - grad[i]) / (1.0 + std::abs(grad[i]));
      worst_grad = std::max(worst_grad, eg);
      bad_grad += eg > 1e-6;

      std::vector<double> gp(m), gm(m);
      relax.constraints(xp.data(), gp.data());
      relax.constraints(xm.data(), gm.data());
      for (int r = 0; r < m; ++r) {
        const double fdj = (gp[r] - gm[r]) / (2 * step);
        const double a = J[static_cast<std::size_t>(r) * n + i];
        const double ej = std::abs(fdj - a) / (1.0 + std::abs(a));
        worst_jac = std::max(worst_jac, ej);
        bad_jac += ej > 1e-6;
      }

      const std::vector<double> lp = lagrangian_gradient(xp), lm = lagrangian_gradient(xm);
      for (int c = 0; c < n; ++c) {
        const double fdh = (lp[c] - lm[c]) / (2 * step);
        const double a = H[static_cast<std::size_t>(c) * n + i];
        const double eh = std::abs(fdh - a) / (1.0 + std::abs(a));
        worst_hess = std::max(worst_hess, eh);
        bad_hess += eh > 1e-5;
      }
    }
    std::cout << "[ fd      ] trial " << trial << ": worst relative error gradient " << worst_grad << ", Jacobian "
              << worst_jac << ", Hessian of the Lagrangian " << worst_hess << "\n";
    EXPECT_EQ(bad_grad, 0) << "worst gradient error " << worst_grad;
    EXPECT_EQ(bad_jac, 0) << "worst Jacobian error " << worst_jac;
    EXPECT_EQ(bad_hess, 0) << "worst Hessian error " << worst_hess;
  }
}

// ---------------------------------------------------------------------------------------
// Every b fixed: the fixed-order NLP.

void expect_fixed_matches(const Instance& in, const std::vector<int>& order) {
  const double reference = fixed_order_energy(in, order);
  ASSERT_TRUE(std::isfinite(reference));
  const AssignmentRelaxation relax(in, RelaxationSetup{}, AssignmentRelaxation::fixings_for_order(in, order));
  NlpPoint start;
  start.x = relax.initial_point_for_order(order, AssignmentStart::Permutation);
  const NlpSummary s = solve_nlp(relax, NlpOptions{}, &start);
  ASSERT_TRUE(has_solution(s.status)) << to_string(s.status) << " " << s.ipopt_status;
  EXPECT_NEAR(s.objective, reference, 1e-6 * reference) << in.name;
  ASSERT_TRUE(relax.order(s.solution.x.data()).has_value());
  EXPECT_EQ(*relax.order(s.solution.x.data()), order);
  std::cout << std::setprecision(10) << "[ fixed b ] " << in.name << ": relaxation " << s.objective << ", fixed order " << reference
            << " (relative difference " << std::abs(s.objective - reference) / reference << "), " << s.iterations
            << " iterations, " << s.wall_time_s << " s\n";
}

TEST(AssignmentRelaxation, AllFixedEqualsFixedOrderOnLin12a) {
  const Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json");
  expect_fixed_matches(in, in.reference_orders.at("paper-multistart"));
}

TEST(AssignmentRelaxation, AllFixedEqualsFixedOrderOnRandomInstance) {
  Instance in = random_instance(5, 11);
  in.name = "random-5";
  std::vector<int> order = sorted_ids(in);
  std::mt19937 rng(4);
  std::shuffle(order.begin(), order.end(), rng);
  expect_fixed_matches(in, order);
}

// ---------------------------------------------------------------------------------------
// All b free.

struct FreeSolve {
  NlpSummary summary;
  double violation = 0.0;
};

FreeSolve solve_free(const AssignmentRelaxation& relax, const std::vector<double>& x0) {
  NlpPoint start;
  start.x = x0;
  FreeSolve f;
  f.summary = solve_nlp(relax, NlpOptions{}, &start);
  f.violation = assignment_violation(relax, f.summary.solution.x);
  return f;
}

void check_free_relaxation(const Instance& in) {
  std::vector<int> order = sorted_ids(in);
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_order;
  do {
    const double e = fixed_order_energy(in, order);
    if (e < best) best = e, best_order = order;
  } while (std::next_permutation(order.begin(), order.end()));
  ASSERT_TRUE(std::isfinite(best));

  const AssignmentRelaxation relax(in, RelaxationSetup{});
  const FreeSolve uniform = solve_free(relax, relax.initial_point());
  const FreeSolve from_best =
      solve_free(relax, relax.initial_point_for_order(best_order, AssignmentStart::Uniform));
  for (const FreeSolve* f : {&uniform, &from_best}) {
    const auto& s = f->summary;
    const auto frac = relax.most_fractional(s.solution.x.data());
    std::cout << std::setprecision(6) << "[ free b  ] " << in.name << " (" << (f == &uniform ? "ascending-id guess" : "best-order guess")
              << ", b = 1/N): status " << to_string(s.status) << " (" << s.ipopt_status << "), relaxation "
              << s.objective << " vs best order " << best << " (ratio " << s.objective / best << "), "
              << s.iterations << " iterations, " << s.wall_time_s << " s, integral "
              << relax.is_integral(s.solution.x.data()) << ", most fractional b(" << frac.visit << ","
              << frac.waypoint << ") = " << frac.value << "\n";
    // The status is whatever Ipopt says; the assertions hold only for a solved point.
    EXPECT_TRUE(has_solution(s.status)) << to_string(s.status) << " " << s.ipopt_status;
    if (!has_solution(s.status)) continue;
    EXPECT_LT(f->violation, 1e-7);
    EXPECT_LT(s.constraint_violation, 1e-6);
    // A relaxation: its feasible set holds every order. A local solve could in
    // principle stop above the best order (the problem is non-convex); on these
    // instances it was measured far below (see the printed ratio).
    EXPECT_LE(s.objective, best * (1.0 + 1e-6));
  }
}

TEST(AssignmentRelaxation, FreeRelaxationOnThreeWaypoints) {
  Instance in = random_instance(3, 21);
  in.name = "random-3";
  check_free_relaxation(in);
}

TEST(AssignmentRelaxation, FreeRelaxationOnFourWaypoints) {
  Instance in = random_instance(4, 22);
  in.name = "random-4";
  check_free_relaxation(in);
}

TEST(AssignmentRelaxation, FreeRootRelaxationOnLin12a) {
  const Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json");
  const std::vector<int> paper = in.reference_orders.at("paper-multistart");
  const double reference = fixed_order_energy(in, paper);
  const AssignmentRelaxation relax(in, RelaxationSetup{});
  const FreeSolve from_paper = solve_free(relax, relax.initial_point_for_order(paper, AssignmentStart::Uniform));
  const FreeSolve from_ids = solve_free(relax, relax.initial_point());
  for (const FreeSolve* f : {&from_paper, &from_ids}) {
    const auto& s = f->summary;
    std::cout << std::setprecision(6) << "[ root    ] LIN-12A ("
              << (f == &from_paper ? "paper-order guess" : "ascending-id guess") << ", b = 1/N): status "
              << to_string(s.status) << " (" << s.ipopt_status << "), relaxation " << s.objective
              << " vs paper order " << reference << ", " << s.iterations << " iterations, " << s.wall_time_s
              << " s, integral " << relax.is_integral(s.solution.x.data()) << "\n";
    EXPECT_TRUE(has_solution(s.status)) << to_string(s.status) << " " << s.ipopt_status;
    if (!has_solution(s.status)) continue;
    EXPECT_LT(f->violation, 1e-7);
    EXPECT_LE(s.objective, reference);
  }
}

}  // namespace
}  // namespace multigoal
