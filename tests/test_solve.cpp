// The fixed-order solver end to end: the paper's instances against reference energies
// from a separate, independent implementation of the same formulation (docs/formulation.md,
// sections 1-3: default robot, GL5 with S = 4, Ipopt 3.11.9 with MUMPS, L-BFGS
// Hessian, tol 1e-8, elbow-down start, minimum phase 0.02 s), recorded when this test was
// written; each result is also checked by the independent replay
// of verify.hpp; mesh refinement; exact invariances of the optimal control problem; and
// honest statuses when the solver is stopped or the problem has no solution.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "collocation/transcription.hpp"
#include "model/instance.hpp"
#include "model/robot_model.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/verify.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

// ---------------------------------------------------------------------------------------
// The paper's instances.

struct PaperCase {
  const char* instance;
  const char* order;  // reference order name in the instance file
  double energy;      // independent implementation, S = 4 (see the top of this file)
};

const PaperCase kPaperCases[] = {
    {"LIN-12A", "paper-multistart", 1.364627}, {"LIN-12B", "paper-multistart", 7.111754},
    {"LIN-18A", "paper-multistart", 3.443377}, {"LIN-18B", "paper-multistart", 4.103725},
    {"LIN-18C", "paper-multistart", 2.734301}, {"LAT-12", "paper-multistart", 53.409245},
    {"LAT-18", "paper-multistart", 25.601499}, {"LIN-18B", "paper-bonmin", 3.967501},
    {"LAT-12", "paper-bonmin", 76.782835},
};

class PaperInstance : public ::testing::TestWithParam<PaperCase> {};

TEST_P(PaperInstance, SolvesVerifiesAndMatchesTheReferenceEnergy) {
  const PaperCase& c = GetParam();
  const Instance instance = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/" + c.instance + ".json");
  ASSERT_TRUE(instance.reference_orders.count(c.order)) << c.instance << " has no order " << c.order;
  const std::vector<int>& order = instance.reference_orders.at(c.order);

  // The default S (3). The reference used S = 4; on these orders S = 3 and S = 4 agree
  // to better than 1e-5 relative (docs/numerics.md, Mesh refinement), far inside the 1e-3 below.
  FixedOrderOptions options;
  const Result r = solve_fixed_order(instance, order, options);
  ASSERT_TRUE(has_solution(r.status)) << to_string(r.status) << " (" << solve_record_to_json(r.solver).dump() << ")";
  EXPECT_EQ(r.order, order);
  EXPECT_EQ(r.passage_times.size(), order.size());
  // Samples chosen from the mesh: at least 4001, at least 16 per shortest segment.
  EXPECT_GE(r.trajectory.size(), 4001u);
  ASSERT_TRUE(r.solver.mesh);
  EXPECT_EQ(r.solver.mesh->outcome, MeshOutcome::Met) << solve_record_to_json(r.solver).dump();

  const VerifyReport rep = verify_result(r, VerifyOptions{});
  for (const auto& f : rep.failures) ADD_FAILURE() << "verify: " << f;
  EXPECT_TRUE(rep.passed);
  EXPECT_LE(rep.max_waypoint_miss, 1e-3);
  EXPECT_LE(rep.goal_miss, 1e-3);
  EXPECT_LE(rep.energy_relative_error, 1e-2);

  const double relative = (r.energy - c.energy) / c.energy;
  EXPECT_LT(std::abs(relative), 1e-3) << "energy " << r.energy << " vs reference " << c.energy;
  std::printf("%-8s %-17s energy %.6f (reference %.6f, %+.2e), %d iterations, %.2f s, miss %.1e m\n",
              c.instance, c.order, r.energy, c.energy, relative, r.solver.iterations, r.wall_time_s,
              rep.max_waypoint_miss);
}

INSTANTIATE_TEST_SUITE_P(Paper, PaperInstance, ::testing::ValuesIn(kPaperCases),
                         [](const ::testing::TestParamInfo<PaperCase>& info) {
                           std::string name = std::string(info.param.instance) + "_" + info.param.order;
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

// ---------------------------------------------------------------------------------------
// Small instances built in code.

Instance small_instance(const std::vector<Vec2>& waypoints, double t_final = 2.0) {
  return test_support::make_instance("small", waypoints, t_final);
}

std::vector<int> identity_order(const Instance& in) {
  std::vector<int> order;
  for (const auto& w : in.waypoints) order.push_back(w.id);
  return order;
}

Result solve(const Instance& in, int segments = 4, int samples = 2001) {
  FixedOrderOptions options;
  options.segments = segments;
  options.samples = samples;
  options.mesh.refine = false;  // the uniform mesh itself is under study
  return solve_fixed_order(in, identity_order(in), options);
}

TEST(FixedOrderSolve, OneWaypointConvergesOnFinerUniformMeshes) {
  // Measured (replay with 20001 torque samples):
  //   S =  1: energy 30.4773073961, replay miss 9.4e-3 m
  //   S =  2: energy 30.8250656728, replay miss 2.0e-4 m
  //   S =  4: energy 30.8381998547, replay miss 2.4e-7 m
  //   S =  8: energy 30.8382531071, replay miss 3.5e-8 m
  //   S = 16: energy 30.8382530661, replay miss 3.6e-8 m
  // Successive differences 3.5e-1, 1.3e-2, 5.3e-5, 4.1e-8 (ratios 26, 250, 1300). From
  // S = 8 on the miss is the replay's own floor (linear torque interpolation between
  // samples 1e-4 s apart), not the transcription's.
  const Instance in = small_instance({{0.3, 1.1}});
  VerifyOptions vo;
  vo.waypoint_tolerance = 1.0;  // report only; the convergence is what is judged
  vo.goal_tolerance = 1.0;
  vo.final_speed_tolerance = 10.0;
  vo.energy_relative_tolerance = 1.0;
  std::vector<double> energy, miss;
  for (int S : {1, 2, 4, 8, 16}) {
    const Result r = solve(in, S, 20001);
    ASSERT_TRUE(has_solution(r.status)) << "S = " << S << ": " << to_string(r.status);
    const VerifyReport rep = verify_result(r, vo);
    energy.push_back(r.energy);
    miss.push_back(std::max(rep.max_waypoint_miss, rep.goal_miss));
    std::printf("S = %2d: energy %.10f, passage %.6f s, replay miss %.2e m, %d iterations\n", S, r.energy,
                r.passage_times[0], miss.back(), r.solver.iterations);
  }
  std::vector<double> diff;
  for (std::size_t i = 0; i + 1 < energy.size(); ++i) diff.push_back(std::abs(energy[i + 1] - energy[i]));
  for (std::size_t i = 0; i + 1 < diff.size(); ++i)
    EXPECT_LT(diff[i + 1], diff[i] / 20.0) << "difference " << i + 1 << " does not shrink enough";
  EXPECT_LT(diff.back(), diff.front() / 1e5);  // |E8 - E16| vs |E1 - E2|
  for (std::size_t i = 0; i + 2 < miss.size(); ++i)  // S = 1, 2, 4, 8
    EXPECT_LT(miss[i + 1], miss[i] / 5.0) << "replay miss does not shrink from step " << i;
  EXPECT_LT(miss.back(), 1e-7);  // S = 16: at the replay floor
}

// The optimal control problem is exactly invariant under these transformations, and so
// is its transcription; a solver that handles the durations, the dynamics and the
// kinematics correctly must reproduce the relations to the solver tolerance.

TEST(FixedOrderSolve, TimeScalingLawIsExact) {
  // tau = M(q) qdd + c(q, qd) with c quadratic in qd: running the same path alpha times
  // slower divides every torque by alpha^2, so E(alpha T) = E(T) / alpha^3, and the
  // passage times scale by alpha (no gravity, no friction, min phase duration inactive).
  const std::vector<Vec2> points = {{0.3, 1.1}, {-0.4, 0.9}};
  const Result fast = solve(small_instance(points, 2.0));
  const Result slow = solve(small_instance(points, 3.0));
  ASSERT_TRUE(has_solution(fast.status));
  ASSERT_TRUE(has_solution(slow.status));
  const double alpha = 1.5;
  EXPECT_NEAR(fast.energy / slow.energy, alpha * alpha * alpha, 1e-6 * alpha * alpha * alpha)
      << fast.energy << " vs " << slow.energy;
  for (std::size_t k = 0; k < fast.passage_times.size(); ++k)
    EXPECT_NEAR(slow.passage_times[k], alpha * fast.passage_times[k], 1e-5);
  EXPECT_GT(fast.passage_times[0], 0.1);  // the bound 0.02 s is not active
  EXPECT_GT(fast.passage_times[1] - fast.passage_times[0], 0.1);
}

TEST(FixedOrderSolve, RotationAndMirrorInvariance) {
  // The dynamics do not depend on q1: rotating every point about the base by phi gives
  // the same energy. Mirroring y -> -y and flipping the elbow maps q -> -q and tau ->
  // -tau: the same energy again.
  Instance base = small_instance({{0.3, 1.1}, {-0.4, 0.9}});
  const Result r0 = solve(base);
  ASSERT_TRUE(has_solution(r0.status));

  const double phi = 0.7;
  auto rotate = [phi](const Vec2& p) {
    return Vec2{std::cos(phi) * p[0] - std::sin(phi) * p[1], std::sin(phi) * p[0] + std::cos(phi) * p[1]};
  };
  Instance rotated = base;
  rotated.start = rotate(base.start);
  rotated.goal = rotate(base.goal);
  for (auto& w : rotated.waypoints) w.p = rotate(w.p);
  const Result r1 = solve(rotated);
  ASSERT_TRUE(has_solution(r1.status));
  EXPECT_NEAR(r1.energy, r0.energy, 1e-6 * r0.energy);
  for (std::size_t k = 0; k < r0.passage_times.size(); ++k)
    EXPECT_NEAR(r1.passage_times[k], r0.passage_times[k], 1e-5);

  Instance mirrored = base;
  auto mirror = [](const Vec2& p) { return Vec2{p[0], -p[1]}; };
  mirrored.start = mirror(base.start);
  mirrored.goal = mirror(base.goal);
  mirrored.elbow = Elbow::Up;
  for (auto& w : mirrored.waypoints) w.p = mirror(w.p);
  const Result r2 = solve(mirrored);
  ASSERT_TRUE(has_solution(r2.status));
  EXPECT_NEAR(r2.energy, r0.energy, 1e-6 * r0.energy);
  ASSERT_EQ(r2.trajectory.size(), r0.trajectory.size());
  for (std::size_t i = 0; i < r0.trajectory.size(); i += 100) {
    EXPECT_NEAR(r2.trajectory.q2[i], -r0.trajectory.q2[i], 1e-4);
    EXPECT_NEAR(r2.trajectory.tau1[i], -r0.trajectory.tau1[i], 1e-3 * (1.0 + std::abs(r0.trajectory.tau1[i])));
  }
  std::printf("energy %.10f, rotated %.10f, mirrored %.10f\n", r0.energy, r1.energy, r2.energy);
}

TEST(FixedOrderSolve, NoMotionNeededGivesZeroEnergy) {
  // The only closed-form optimum found: every visit point at the start's end-effector
  // position. Staying at rest is feasible and costs 0, and the cost is >= 0, so the
  // optimum is exactly 0 (with any durations). Instances reject coincident points, so
  // the transcription is built directly. (A motion of one joint alone is not exact: the
  // coupling torque on the other joint makes the optimum move both.)
  const RobotParams robot;
  const RobotModel model(robot);
  TranscriptionSetup setup;
  setup.robot = robot;
  setup.start_q = *model.inverse_kinematics({1.0843, 0.459365}, Elbow::Down);
  const Vec2 here = model.forward_kinematics(setup.start_q);
  setup.visit_points = {here};
  setup.goal = here;
  setup.t_final = 2.0;
  setup.segments = 2;
  const FixedOrderTranscription problem(setup);
  const NlpSummary s = solve_nlp(problem, NlpOptions{});
  ASSERT_TRUE(has_solution(s.status)) << s.ipopt_status;
  EXPECT_LT(s.objective, 1e-10);
  EXPECT_GE(s.objective, -1e-14);
  for (int n = 0; n < problem.num_nodes(); ++n) {
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(s.solution.x[problem.state_index(n, j)], setup.start_q[j], 1e-5) << "node " << n;
      EXPECT_NEAR(s.solution.x[problem.state_index(n, 2 + j)], 0.0, 1e-5) << "node " << n;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Statuses.

// The default guess, the surrogate's durations, against the minimum-jerk one: the same
// energy (0.01%) in fewer Ipopt iterations over every 2-opt neighbour of a 7-waypoint
// order, and where the two differ the surrogate's start may only find the lower optimum.
// Far from its optimum the reduced Hessian of the free durations is indefinite: from the
// spline guess many steps need an inertia correction, from the surrogate's few.
TEST(FixedOrderSolve, SurrogateGuessReachesTheSplineGuessEnergyInFewerIterations) {
  const Instance in = test_support::random_instance(21, 7);
  FixedOrderOptions spline, surrogate;
  spline.samples = surrogate.samples = 2;
  spline.guess = DurationGuess::Spline;
  ASSERT_EQ(surrogate.guess, DurationGuess::Surrogate);  // the default
  int spline_iterations = 0, surrogate_iterations = 0, agree = 0, total = 0;
  int spline_corrections = 0, surrogate_corrections = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = i + 1; j < 7; ++j) {
      std::vector<int> order = {1, 2, 3, 4, 5, 6, 7};
      std::reverse(order.begin() + i, order.begin() + j + 1);
      const Result a = solve_fixed_order(in, order, spline);
      const Result b = solve_fixed_order(in, order, surrogate);
      ASSERT_TRUE(has_solution(a.status) && has_solution(b.status)) << "reversal " << i << ".." << j;
      EXPECT_EQ(a.solver.initial_guess, "spline");
      EXPECT_EQ(b.solver.initial_guess, "surrogate");
      ++total;
      if (std::abs(b.energy - a.energy) > 1e-4 * a.energy) {
        EXPECT_LT(b.energy, a.energy) << "reversal " << i << ".." << j << ": only a lower optimum may differ";
        continue;
      }
      ++agree;
      spline_iterations += a.solver.iterations;
      surrogate_iterations += b.solver.iterations;
      EXPECT_LE(a.solver.inertia_corrections, a.solver.iterations);
      EXPECT_LE(b.solver.inertia_corrections, b.solver.iterations);
      spline_corrections += a.solver.inertia_corrections;
      surrogate_corrections += b.solver.inertia_corrections;
    }
  EXPECT_GE(agree, total * 9 / 10);
  EXPECT_LT(surrogate_iterations, spline_iterations);
  EXPECT_GT(spline_corrections, spline_iterations / 5);
  EXPECT_LE(surrogate_corrections, surrogate_iterations / 5);
  std::printf("[ measured ] %d 2-opt neighbours, %d agree: Ipopt iterations spline guess %d (%d with an inertia "
              "correction), surrogate guess %d (%d)\n",
              total, agree, spline_iterations, spline_corrections, surrogate_iterations, surrogate_corrections);
}

// From the surrogate's durations the start is near the optimum, and the solve begins with
// the small barrier of a warm start: the same optima in fewer iterations.
TEST(FixedOrderSolve, ACloseStartReachesTheSameOptimumInFewerIterations) {
  const Instance in = test_support::random_instance(21, 7);
  FixedOrderOptions options;
  int far_iterations = 0, close_iterations = 0, agree = 0, total = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = i + 1; j < 7; ++j) {
      std::vector<int> order = {1, 2, 3, 4, 5, 6, 7};
      std::reverse(order.begin() + i, order.begin() + j + 1);
      TranscriptionSetup setup = fixed_order_setup(in, order, options);
      SurrogateOptions surrogate;
      surrogate.min_phase_duration = options.min_phase_duration;
      setup.initial_durations = estimate_energy(in, order, surrogate).durations;
      const FixedOrderTranscription problem(setup);
      NlpOptions far = options.nlp, close = options.nlp;
      close.close_start = true;
      const NlpSummary a = solve_nlp(problem, far);
      const NlpSummary b = solve_nlp(problem, close);
      ASSERT_TRUE(has_solution(a.status) && has_solution(b.status)) << "reversal " << i << ".." << j;
      ++total;
      if (std::abs(b.objective - a.objective) > 1e-8 * a.objective) continue;
      ++agree;
      far_iterations += a.iterations;
      close_iterations += b.iterations;
    }
  EXPECT_GE(agree, total * 9 / 10);
  EXPECT_LT(close_iterations, far_iterations);
  std::printf("[ measured ] %d 2-opt neighbours, %d agree to 1e-8: Ipopt iterations from mu 1e-3 %d, from the close "
              "start's %d\n",
              total, agree, far_iterations, close_iterations);
}

// The count is Ipopt's own: the iterations its log prints with a regularisation (lg(rg)
// not "-"), read from that log.
TEST(FixedOrderSolve, InertiaCorrectionsAreTheIterationsIpoptLogsARegularisationFor) {
  const Instance in = test_support::random_instance(21, 7);
  FixedOrderOptions options;
  options.guess = DurationGuess::Spline;  // a start where many steps need a correction
  TranscriptionSetup setup = fixed_order_setup(in, {1, 2, 3, 4, 5, 6, 7}, options);
  const FixedOrderTranscription problem(setup);
  NlpOptions nlp;
  nlp.print_level = 5;
  const std::string log = (test_support::make_scratch("ipopt-log") / "ipopt.log").string();
  std::fflush(stdout);
  const int saved = ::dup(1);
  ASSERT_GE(saved, 0);
  FILE* file = std::fopen(log.c_str(), "w");
  ASSERT_NE(file, nullptr);
  ::dup2(::fileno(file), 1);
  const NlpSummary s = solve_nlp(problem, nlp);
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
  std::fclose(file);
  ASSERT_TRUE(has_solution(s.status)) << s.ipopt_status;

  std::ifstream in_log(log);
  std::string line;
  int iterations = 0, regularised = 0;
  bool in_table = false;
  while (std::getline(in_log, line)) {
    if (line.rfind("iter    objective", 0) == 0) {
      in_table = true;
      continue;
    }
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (!in_table || f.size() < 10 || f[0].find_first_not_of("0123456789r") != std::string::npos) continue;
    if (f[0] == "0") continue;  // the starting point: no step
    ++iterations;
    if (f[6] != "-") ++regularised;
  }
  EXPECT_EQ(iterations, s.iterations);
  EXPECT_EQ(regularised, s.inertia_corrections);
  EXPECT_GT(s.inertia_corrections, 0);
}

TEST(FixedOrderSolve, IterationLimitIsReportedWithoutATrajectory) {
  const Instance in = small_instance({{0.3, 1.1}, {-0.4, 0.9}});
  FixedOrderOptions options;
  options.nlp.max_iterations = 1;
  const Result r = solve_fixed_order(in, identity_order(in), options);
  EXPECT_EQ(r.status, Status::IterationLimit);
  EXPECT_FALSE(has_solution(r.status));
  EXPECT_TRUE(std::isnan(r.energy));
  EXPECT_EQ(r.trajectory.size(), 0u);
  EXPECT_TRUE(r.passage_times.empty());
  EXPECT_EQ(r.solver.iterations, 1);
  EXPECT_THROW(verify_result(r, VerifyOptions{}), InputError);
}

TEST(FixedOrderSolve, TimeLimitIsReportedWithoutATrajectory) {
  const Instance in = small_instance({{0.3, 1.1}, {-0.4, 0.9}});
  FixedOrderOptions options;
  options.nlp.time_limit_s = 1e-6;
  const Result r = solve_fixed_order(in, identity_order(in), options);
  EXPECT_EQ(r.status, Status::TimeLimit);
  EXPECT_TRUE(std::isnan(r.energy));
  EXPECT_EQ(r.trajectory.size(), 0u);
  EXPECT_LT(r.wall_time_s, 1.0);
}

TEST(FixedOrderSolve, UnreachableVisitPointIsANonSolutionStatusNotACrash) {
  // Instance validation rejects this point; the transcription takes it as given.
  const RobotParams robot;
  const RobotModel model(robot);
  TranscriptionSetup setup;
  setup.robot = robot;
  setup.start_q = *model.inverse_kinematics({1.0843, 0.459365}, Elbow::Down);
  setup.visit_points = {{2.6, 0.0}};  // reach is 2
  setup.goal = {0.637747, 0.174476};
  setup.t_final = 2.0;
  setup.segments = 2;
  const FixedOrderTranscription problem(setup);
  NlpOptions options;
  options.max_iterations = 300;
  const NlpSummary s = solve_nlp(problem, options);
  std::printf("unreachable visit point: %s (%s), %d iterations, violation %.3g\n", to_string(s.status),
              s.ipopt_status.c_str(), s.iterations, s.constraint_violation);
  EXPECT_FALSE(has_solution(s.status));
  EXPECT_NE(s.status, Status::NotRun);
  EXPECT_NE(s.status, Status::Interrupted);
  EXPECT_GT(s.constraint_violation, 0.5);  // at least 2.6 - 2 = 0.6 m from the point
}

TEST(FixedOrderSolve, BadOrderAndOptionsAreInputErrors) {
  const Instance in = small_instance({{0.3, 1.1}, {-0.4, 0.9}});
  FixedOrderOptions options;
  EXPECT_THROW(solve_fixed_order(in, {1}, options), InputError);
  EXPECT_THROW(solve_fixed_order(in, {1, 1}, options), InputError);
  EXPECT_THROW(solve_fixed_order(in, {1, 3}, options), InputError);
  FixedOrderOptions bad = options;
  bad.segments = 0;
  EXPECT_THROW(solve_fixed_order(in, {1, 2}, bad), InputError);
  bad = options;
  bad.samples = 1;
  EXPECT_THROW(solve_fixed_order(in, {1, 2}, bad), InputError);
  bad = options;
  bad.min_phase_duration = in.t_final / 3.0;  // 3 phases: no room left
  EXPECT_THROW(solve_fixed_order(in, {1, 2}, bad), InputError);
  bad = options;
  bad.nlp.tolerance = -1.0;
  EXPECT_THROW(solve_fixed_order(in, {1, 2}, bad), InputError);
}

}  // namespace
}  // namespace multigoal
