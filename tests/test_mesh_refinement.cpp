// Mesh refinement (src/collocation/mesh_refinement.hpp, solve_fixed_order): the error estimate, the
// transfer between meshes, and the two cases where one fixed mesh of S = 3 reported
// "optimal" for a motion far from the truth. The references are independent of
// the refinement: a cold solve on a much finer uniform mesh, and the per-phase replay of
// verify, which shares nothing with the transcription.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <string>
#include <vector>

#include "collocation/mesh_refinement.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/verify.hpp"
#include "test_support.hpp"

using namespace multigoal;

namespace {

std::string fixture(const std::string& name) {
  return std::string(MULTIGOAL_INSTANCES_DIR) + "/../tests/fixtures/accuracy/" + name;
}

// These cases were found with the minimum-jerk guess, from which the coarse solve lands in
// a spurious optimum (from the surrogate's durations, the default, S = 3 is right on both
// to 3e-5), so that is the guess they use: they test that refinement repairs a coarse
// solve that is wrong, not that the start avoids one.
FixedOrderOptions spline_guess() {
  FixedOrderOptions o;
  o.guess = DurationGuess::Spline;
  return o;
}

Result solve_uniform(const Instance& in, const std::vector<int>& order, int segments) {
  FixedOrderOptions o = spline_guess();
  o.segments = segments;
  o.mesh.refine = false;
  return solve_fixed_order(in, order, o);
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// The default solve against a cold uniform solve at S_ref and the per-phase replay at 1 mm;
// the uniform S = 3 solve of the same order must be off by coarse_error_at_least (0: not
// required), or the case tests no repair.
void expect_refinement_repairs(const Instance& in, const std::vector<int>& order, int reference_segments,
                               double coarse_error_at_least) {
  const Result coarse = solve_uniform(in, order, 3);
  const Result reference = solve_uniform(in, order, reference_segments);
  const Result refined = solve_fixed_order(in, order, spline_guess());
  ASSERT_TRUE(has_solution(coarse.status) && has_solution(reference.status));
  ASSERT_EQ(refined.status, Status::Optimal) << solve_record_to_json(refined.solver).dump();
  std::printf("[ measured ] %s: S=3 %.6f, refined %.6f (%s, %d solves), S=%d %.6f\n", in.name.c_str(), coarse.energy,
              refined.energy, describe_mesh(*refined.solver.mesh).c_str(), refined.nlp_solves,
              reference_segments, reference.energy);
  if (coarse_error_at_least > 0) {
    EXPECT_GT(relative(coarse.energy, reference.energy), coarse_error_at_least) << "the coarse mesh is no longer wrong here";
  }
  EXPECT_LT(relative(refined.energy, reference.energy), 1e-4);

  VerifyOptions vo;  // per-phase replay, 1 mm
  const VerifyReport rep = verify_result(refined, vo);
  for (const auto& f : rep.failures) ADD_FAILURE() << "verify: " << f;
  EXPECT_LT(rep.max_waypoint_miss, 1e-3);
}

}  // namespace

TEST(MeshRefinement, FastFiveWaypointOrderMatchesAFineMesh) {
  // Generated (random, 5 points, seed 2, t_final 2.5 s). On S = 3 this order reported
  // "optimal" at 1175.4 where the motion needs 382.23.
  const Instance in = load_instance(fixture("fast-5.json"));
  expect_refinement_repairs(in, {3, 2, 1, 4, 5}, 16, 0.5);
}

TEST(MeshRefinement, TwentyScatteredPointsNearestOrderMatchesAFineMesh) {
  // `generate random --points 20 --seed 1`, the nearest-neighbour order: S = 3 said 72.56,
  // the motion needs 42.53 (independent solver: 42.531892). Since Ipopt runs without
  // second-order corrections (max_soc 0, docs/numerics.md, Solver settings) the S = 3 solve from the spline guess
  // no longer lands in that spurious optimum (nor on 15 other orders of this instance), so
  // the case checks the refined solve against the fine mesh and the replay only; the
  // fast 5-waypoint case above still starts from a wrong coarse solve.
  const Instance in = load_instance(fixture("random-20-seed1.json"));
  const std::vector<int> order = {12, 8, 13, 11, 18, 7, 6, 16, 4, 2, 17, 14, 1, 3, 5, 9, 10, 20, 19, 15};
  expect_refinement_repairs(in, order, 12, 0.0);
}

TEST(MeshRefinement, EstimateFallsAtTheSchemesOrder) {
  // The same order on uniform meshes of S = 4, 8, 16: the drift and the energy gap should
  // fall like H^5 (the interpolant's degree), i.e. by about 32 per halving. Asserted: more
  // than 16 (order above 4) per halving, for both parts.
  const Instance in = load_instance(fixture("random-20-seed1.json"));
  const std::vector<int> order = {12, 8, 13, 11, 18, 7, 6, 16, 4, 2, 17, 14, 1, 3, 5, 9, 10, 20, 19, 15};
  std::vector<double> drift, gap;
  for (int S : {4, 8, 16}) {
    FixedOrderOptions o;
    o.segments = S;
    o.mesh.refine = false;
    const TranscriptionSetup setup = fixed_order_setup(in, order, o);
    const FixedOrderTranscription problem(setup);
    NlpPoint solution;
    const Result r = solve_fixed_order(in, order, o, nullptr, &solution);
    ASSERT_TRUE(has_solution(r.status));
    double d = 0.0, g = 0.0;
    for (const auto& e : estimate_phase_errors(problem, solution.x.data())) {
      d = std::max(d, e.drift_m);
      g += e.energy_gap;
    }
    drift.push_back(d);
    gap.push_back(g);
    std::printf("[ measured ] S = %2d: energy %.9f, drift %.3e m, energy gap %.3e\n", S, r.energy, d, g);
  }
  for (std::size_t i = 0; i + 1 < drift.size(); ++i) {
    EXPECT_GT(drift[i] / drift[i + 1], 16.0) << "halving " << i;
    EXPECT_GT(gap[i] / gap[i + 1], 16.0) << "halving " << i;
  }
}

TEST(MeshRefinement, TransferKeepsTheMotion) {
  // A solution moved onto a mesh with other segment counts samples the same interpolant:
  // at any time the state agrees, and the energy by the fine rule is that of the source.
  const Instance in = test_support::random_instance(3, 4);
  const std::vector<int> order = {1, 2, 3, 4};
  FixedOrderOptions o;
  o.mesh.refine = false;
  TranscriptionSetup setup = fixed_order_setup(in, order, o);
  const FixedOrderTranscription coarse(setup);
  NlpPoint solution;
  ASSERT_TRUE(has_solution(solve_fixed_order(in, order, o, nullptr, &solution).status));
  setup.phase_segments = {6, 3, 9, 4, 12};
  const FixedOrderTranscription fine(setup);
  const std::vector<double> y = transfer_solution(coarse, solution.x.data(), fine);
  ASSERT_EQ(static_cast<int>(y.size()), fine.num_variables());
  double worst = 0.0;
  for (int p = 0; p < fine.num_phases(); ++p) {
    const double h = y[fine.duration_index(p)];
    for (int i = 0; i <= 10; ++i) {
      const auto a = coarse.interpolate(solution.x.data(), p, h * i / 10.0);
      const auto b = fine.interpolate(y.data(), p, h * i / 10.0);
      for (int j = 0; j < 2; ++j) worst = std::max({worst, std::abs(a.q[j] - b.q[j]), std::abs(a.qd[j] - b.qd[j])});
    }
  }
  // The fine mesh's own Hermite interpolant through the sampled values differs from the
  // source polynomial only where the source's segment boundaries fall inside a segment.
  EXPECT_LT(worst, 1e-3);
  double e_coarse = 0.0, e_fine = 0.0;
  for (const auto& e : estimate_phase_errors(coarse, solution.x.data())) e_coarse += e.energy;
  for (const auto& e : estimate_phase_errors(fine, y.data())) e_fine += e.energy;
  EXPECT_LT(relative(e_fine, e_coarse), 1e-3);
}

TEST(MeshRefinement, SegmentCountsGrowOnlyWhereOverTolerance) {
  const std::vector<int> next = refined_segment_counts({3, 3, 3, 3, 40}, {0.5, 1.0, 2.0, 1e9, 1e9}, 48);
  EXPECT_EQ(next[0], 3);  // met
  EXPECT_EQ(next[1], 3);  // exactly at tolerance: met
  EXPECT_EQ(next[2], 4);  // (1.25 * 2)^(1/5) * 3 = 3.6: at least one more
  EXPECT_EQ(next[3], 12); // at most four times as many per pass
  EXPECT_EQ(next[4], 48); // and never past the cap
  EXPECT_EQ(refined_segment_counts({3}, {std::nan("")}, 48)[0], 12);  // NaN is not "met"
}

TEST(MeshRefinement, PassCapSaysInaccurate) {
  // One solve allowed: the coarse estimate is far over tolerance, and the result must say
  // so rather than "optimal".
  const Instance in = load_instance(fixture("fast-5.json"));
  FixedOrderOptions o;
  o.mesh.max_passes = 1;
  const Result r = solve_fixed_order(in, {3, 2, 1, 4, 5}, o);
  EXPECT_EQ(r.status, Status::Inaccurate);
  ASSERT_TRUE(r.solver.mesh);
  EXPECT_EQ(r.solver.mesh->outcome, MeshOutcome::PassCap);
  EXPECT_GT(r.solver.mesh->worst_ratio, 1.0);
  EXPECT_EQ(r.nlp_solves, 1);
  EXPECT_FALSE(r.trajectory.t.empty());  // a trajectory, with its (untrusted) energy
  // Refinement off: Ipopt's word only, and the result says that no check was made.
  o.mesh.refine = false;
  const Result u = solve_fixed_order(in, {3, 2, 1, 4, 5}, o);
  EXPECT_EQ(u.status, Status::Optimal);
  ASSERT_TRUE(u.solver.mesh);
  EXPECT_EQ(u.solver.mesh->outcome, MeshOutcome::Off);
}

TEST(MeshRefinement, PaperOrdersNeedAtMostOneExtraSolve) {
  // On the paper's instances S = 3 is close to tolerance already: refinement may touch a
  // phase or two (measured: LAT-12 and LAT-18, one phase next to the start), no more.
  for (const char* name : {"LIN-12A", "LAT-18"}) {
    const Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/" + name + ".json");
    const Result r = solve_fixed_order(in, in.reference_orders.at("paper-multistart"), FixedOrderOptions{});
    EXPECT_EQ(r.status, Status::Optimal) << name;
    EXPECT_LE(r.nlp_solves, 2) << name << ": " << solve_record_to_json(r.solver).dump();
  }
}

TEST(MeshRefinement, CommandLineAndSummarySayInaccurate) {
  const auto dir = std::filesystem::temp_directory_path() / ("mg-mesh-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string in = test_support::quote(fixture("fast-5.json"));
  const std::string capped = (dir / "capped.json").string(), refined = (dir / "refined.json").string();
  const auto a = test_support::run_multigoal(
      dir, "solve " + in + " --order 2,3,1,4,5 --mesh-max-passes 1 --out " + test_support::quote(capped));
  EXPECT_EQ(a.code, 0) << a.err;  // a trajectory, with a warning
  EXPECT_NE(a.out.find("inaccurate"), std::string::npos) << a.out;
  EXPECT_NE(a.err.find("NOT met"), std::string::npos) << a.err;
  EXPECT_EQ(nlohmann::json::parse(test_support::read_text(capped))["status"], "inaccurate");
  const auto b = test_support::run_multigoal(
      dir, "solve " + in + " --order 2,3,1,4,5 --out " + test_support::quote(refined));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("status:        optimal"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("met after"), std::string::npos) << b.out;
  const auto s = test_support::run_multigoal(
      dir, "summary " + test_support::quote(capped) + " " + test_support::quote(refined));
  EXPECT_NE(s.out.find("| inaccurate |"), std::string::npos) << s.out;
  std::filesystem::remove_all(dir);
}
