// The energy / cycle-time trade-off (heuristic/tradeoff.hpp, `multigoal tradeoff`). On a
// generated 5-waypoint instance with a torque limit at 60% of its unconstrained peak: the
// energies fall as t_final grows, the limit binds at the short end, and the shortest
// feasible cycle's bracket holds (the order solved again has no motion at its lower end
// and one at its upper end) within the tolerance, whether the grid brackets it or the
// search has to step down first. Without limits, gravity and friction the energies of one
// order scale as T^-3 exactly and the shortest cycle ends at the floor
// phases * min_phase_duration. The command: a grid below the feasible range exits 3, bad
// grids and a bad --out exit 2 before any solving, and --out writes the three files.
//
// The heuristic runs as --paper-only with --nlp-top 4 (a few NLPs per point): what is
// tested is the curve around it, not the order search.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "heuristic/tradeoff.hpp"
#include "model/instance.hpp"
#include "model/instance_families.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::quote;
using test_support::read_text;
namespace fs = std::filesystem;
using nlohmann::json;

// random-5-seed1 (t_final 5 s by the generator's rule). Its best order's unconstrained
// peaks at 5 s are |tau1| 1.9185, |tau2| 1.1842 N m.
Instance unlimited_instance() {
  FamilySpec spec;
  spec.family = Family::Random;
  spec.points = 5;
  spec.seed = 1;
  return generate_instance(spec);
}

// The same with |tau_i| limited to 60% of those peaks: feasible down to just under 5 s.
Instance limited_instance() {
  Instance in = unlimited_instance();
  in.name = "random-5-seed1-torque60";
  in.robot.limits.torque = {0.6 * 1.9185, 0.6 * 1.1842};
  return in;
}

TradeoffOptions quick_options(double a, double b, int n) {
  TradeoffOptions o;
  o.t_final_min = a;
  o.t_final_max = b;
  o.points = n;
  o.heuristic.improve = false;          // --paper-only
  o.heuristic.multistart.nlp_top = 4;   // --nlp-top 4
  o.heuristic.multistart.jobs = 1;   // ctest runs two tests at once on two cores
  return o;
}

// The order solved again at the bracket's two ends: no motion below, one above.
void expect_bracket_holds(const Instance& in, const TradeoffReport& rep) {
  const ShortestCycle& sc = rep.shortest;
  ASSERT_TRUE(sc.searched);
  EXPECT_TRUE(sc.converged) << sc.stop_reason;
  EXPECT_EQ(sc.stop_reason, "tolerance");
  EXPECT_LT(sc.t_infeasible, sc.t_feasible);
  EXPECT_LE((sc.t_feasible - sc.t_infeasible) / sc.t_feasible, rep.options.bisection_tolerance);
  EXPECT_DOUBLE_EQ(sc.relative_width, (sc.t_feasible - sc.t_infeasible) / sc.t_feasible);
  const FixedOrderOptions& solve = rep.options.heuristic.multistart.solve;
  const Result above = solve_fixed_order(with_t_final(in, sc.t_feasible), sc.order, solve);
  EXPECT_TRUE(has_solution(above.status)) << to_string(above.status) << " at " << sc.t_feasible;
  EXPECT_NEAR(above.energy, sc.energy, 1e-9 * sc.energy);
  ASSERT_FALSE(sc.lower_is_floor);
  const Result below = solve_fixed_order(with_t_final(in, sc.t_infeasible), sc.order, solve);
  EXPECT_FALSE(has_solution(below.status)) << to_string(below.status) << " at " << sc.t_infeasible;
  EXPECT_EQ(below.status, sc.infeasible_status);
}

TEST(Tradeoff, WithATorqueLimitTheEnergyFallsAsTFinalGrowsAndTheBisectionBracketHolds) {
  const Instance in = limited_instance();
  const TradeoffReport rep = run_tradeoff(in, quick_options(4, 8, 5));
  ASSERT_EQ(rep.grid.size(), 5u);
  EXPECT_FALSE(rep.interrupted);
  for (std::size_t k = 0; k < rep.grid.size(); ++k) {
    EXPECT_EQ(rep.grid[k].kind, TradeoffStep::Grid);
    EXPECT_DOUBLE_EQ(rep.grid[k].t_final, 8.0 - k);  // largest first
  }
  // Every point seeded with the order of the point before it.
  EXPECT_TRUE(rep.grid[0].seed_orders.empty());
  for (std::size_t k = 1; k < rep.grid.size(); ++k) {
    ASSERT_EQ(rep.grid[k].seed_orders.size(), 1u);
    EXPECT_EQ(rep.grid[k].seed_orders[0], rep.grid[k - 1].order);
  }
  // 8, 7, 6 and 5 s have a motion, 4 s none (the limit allows no 4 s cycle of any order
  // the heuristic tries).
  std::vector<const TradeoffPoint*> feasible;
  for (const auto& p : rep.grid)
    if (p.feasible()) feasible.push_back(&p);
  ASSERT_GE(feasible.size(), 3u);
  EXPECT_EQ(rep.feasible_points(), static_cast<int>(feasible.size()));
  EXPECT_FALSE(rep.grid.back().feasible()) << rep.grid.back().status_label;
  EXPECT_TRUE(std::isnan(rep.grid.back().energy));  // no energy without a motion
  EXPECT_FALSE(rep.grid.back().has_peaks);
  for (std::size_t k = 1; k < feasible.size(); ++k)
    EXPECT_GT(feasible[k]->energy, feasible[k - 1]->energy)
        << "t_final " << feasible[k]->t_final << " against " << feasible[k - 1]->t_final;
  // Peaks within the limit (an accurate motion to the mesh's limit tolerance, 5e-4 between
  // collocation points; an inaccurate one, whose mesh missed it, to 1%); at the longest
  // cycle well under it, at the shortest it binds.
  for (const auto* p : feasible) {
    ASSERT_TRUE(p->has_peaks);
    const double slack = is_accurate(p->status) ? 1e-3 : 1e-2;
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(p->peaks.torque_share[j], p->peaks.torque[j] / in.robot.limits.torque[j], 1e-12);
      EXPECT_LE(p->peaks.torque_share[j], 1.0 + slack) << "joint " << j + 1 << " at " << p->t_final;
      EXPECT_TRUE(std::isnan(p->peaks.speed_share[j]));  // no speed limit
      EXPECT_GT(p->peaks.speed[j], 0.0);
    }
  }
  EXPECT_LT(std::max(feasible.front()->peaks.torque_share[0], feasible.front()->peaks.torque_share[1]), 0.8);
  EXPECT_GT(std::max(feasible.back()->peaks.torque_share[0], feasible.back()->peaks.torque_share[1]), 0.99);

  // The grid brackets the end (5 s feasible, 4 s not): bisection only, inside the bracket.
  const ShortestCycle& sc = rep.shortest;
  EXPECT_EQ(sc.order, feasible.back()->order);
  ASSERT_FALSE(rep.steps.empty());
  for (const auto& s : rep.steps) {
    EXPECT_EQ(s.kind, TradeoffStep::Bisection);
    EXPECT_GT(s.t_final, rep.grid.back().t_final);
    EXPECT_LT(s.t_final, feasible.back()->t_final);
    EXPECT_EQ(s.order, sc.order);
  }
  EXPECT_GE(sc.t_infeasible, rep.grid.back().t_final);
  EXPECT_LE(sc.t_feasible, feasible.back()->t_final);
  expect_bracket_holds(in, rep);

  // The machine-readable outputs say the same.
  const json j = tradeoff_to_json(rep);
  EXPECT_EQ(j["instance"], in.name);
  EXPECT_EQ(j["options"]["t_final"], "4:8:5");
  EXPECT_EQ(j["options"]["points"], 5);
  EXPECT_EQ(j["options"]["heuristic"]["improve"], false);
  ASSERT_EQ(j["grid"].size(), rep.grid.size());
  EXPECT_TRUE(j["grid"].back()["energy"].is_null());
  EXPECT_EQ(j["grid"].back()["feasible"], false);
  EXPECT_EQ(j["steps"].size(), rep.steps.size());
  EXPECT_EQ(j["shortest_feasible"]["t_feasible"].get<double>(), sc.t_feasible);
  EXPECT_EQ(j["shortest_feasible"]["t_infeasible"].get<double>(), sc.t_infeasible);
  EXPECT_NE(j["shortest_feasible"]["note"].get<std::string>().find("not a proof"), std::string::npos);
  std::istringstream csv(tradeoff_csv(rep));
  std::string line;
  int rows = 0, bisection_rows = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("kind,t_final_s,status,", 0), 0u) << line;
  while (std::getline(csv, line)) {
    ++rows;
    if (line.rfind("bisection,", 0) == 0) ++bisection_rows;
  }
  EXPECT_EQ(rows, static_cast<int>(rep.grid.size() + rep.steps.size()));
  EXPECT_EQ(bisection_rows, static_cast<int>(rep.steps.size()));
}

TEST(Tradeoff, WhenTheWholeGridIsFeasibleTheSearchStepsDownFirst) {
  const Instance in = limited_instance();
  const TradeoffReport rep = run_tradeoff(in, quick_options(6, 8, 2));
  ASSERT_EQ(rep.feasible_points(), 2);
  ASSERT_FALSE(rep.steps.empty());
  // 6 s halved: 3 s, no motion; then bisection between 3 and 6 s.
  EXPECT_EQ(rep.steps[0].kind, TradeoffStep::StepDown);
  EXPECT_DOUBLE_EQ(rep.steps[0].t_final, 3.0);
  EXPECT_FALSE(rep.steps[0].feasible());
  for (std::size_t k = 1; k < rep.steps.size(); ++k) EXPECT_EQ(rep.steps[k].kind, TradeoffStep::Bisection);
  EXPECT_GT(rep.shortest.t_infeasible, 3.0);
  EXPECT_LT(rep.shortest.t_feasible, 6.0);
  // Halving [3, 6] to 1% of ~5 s takes 6 or 7 solves.
  EXPECT_LE(rep.steps.size(), 1u + 7u);
  expect_bracket_holds(in, rep);
}

TEST(Tradeoff, WithoutLimitsGravityOrFrictionOneOrdersEnergiesScaleAsTMinusThree) {
  const Instance in = unlimited_instance();
  ASSERT_FALSE(in.robot.limits.any());
  ASSERT_EQ(in.robot.gravity, 0.0);
  ASSERT_FALSE(in.robot.friction.any());
  // One fixed order at two horizons.
  const std::vector<int> order = in.reference_orders.at("generator");
  FixedOrderOptions solve;
  const Result r1 = solve_fixed_order(with_t_final(in, 3.0), order, solve);
  const Result r2 = solve_fixed_order(with_t_final(in, 7.0), order, solve);
  ASSERT_TRUE(is_accurate(r1.status) && is_accurate(r2.status));
  EXPECT_NEAR(r1.energy / r2.energy, std::pow(7.0 / 3.0, 3), 1e-4 * std::pow(7.0 / 3.0, 3));

  // The curve: the seeded order stays, so E T^3 is one constant; and nothing but the
  // floor ends it.
  TradeoffOptions o = quick_options(3, 6, 4);
  o.bisection_tolerance = 0.05;
  const TradeoffReport rep = run_tradeoff(in, o);
  ASSERT_EQ(rep.feasible_points(), 4);
  const double c = rep.grid[0].energy * std::pow(rep.grid[0].t_final, 3);
  for (const auto& p : rep.grid) {
    EXPECT_EQ(p.order, rep.grid[0].order);
    EXPECT_NEAR(p.energy * std::pow(p.t_final, 3), c, 1e-4 * c) << "t_final " << p.t_final;
  }
  const double floor = 6 * solve.min_phase_duration;  // 6 phases
  EXPECT_DOUBLE_EQ(rep.floor_t_final, floor);
  const ShortestCycle& sc = rep.shortest;
  ASSERT_TRUE(sc.searched);
  EXPECT_TRUE(sc.lower_is_floor);
  EXPECT_EQ(sc.infeasible_source, "floor");
  EXPECT_DOUBLE_EQ(sc.t_infeasible, floor);
  EXPECT_TRUE(sc.converged);
  EXPECT_GT(sc.t_feasible, floor);
  EXPECT_LE((sc.t_feasible - floor) / sc.t_feasible, 0.05);
  for (const auto& s : rep.steps) EXPECT_TRUE(s.feasible()) << to_string(s.kind) << " " << s.t_final;
}

TEST(Tradeoff, GridOptionsAreCheckedBeforeAnySolving) {
  const Instance in = limited_instance();
  TradeoffOptions o = quick_options(4, 8, 5);
  EXPECT_NO_THROW(o.validate(in));
  parse_t_final_grid("2.5:6:9", o);
  EXPECT_DOUBLE_EQ(o.t_final_min, 2.5);
  EXPECT_DOUBLE_EQ(o.t_final_max, 6.0);
  EXPECT_EQ(o.points, 9);
  const std::vector<double> g = o.grid_descending();
  ASSERT_EQ(g.size(), 9u);
  EXPECT_DOUBLE_EQ(g.front(), 6.0);
  EXPECT_DOUBLE_EQ(g.back(), 2.5);
  EXPECT_NEAR(g[1], 6.0 - 3.5 / 8, 1e-12);
  for (const char* bad : {"", "4", "4:8", "4:8:5:1", "a:8:5", "4:8:x", "4:8:5.5", "4::5", "4:8:"})
    EXPECT_THROW(parse_t_final_grid(bad, o), InputError) << bad;
  for (const char* bad : {"0:8:5", "-1:8:5", "8:4:5", "4:4:5", "4:8:1", "4:8:0", "0.1:8:5", "0.12:8:5"}) {
    TradeoffOptions b = quick_options(1, 2, 3);
    parse_t_final_grid(bad, b);
    EXPECT_THROW(b.validate(in), InputError) << bad;  // 0.12 s = 6 phases * 0.02 s: the floor
  }
  TradeoffOptions t = quick_options(4, 8, 5);
  t.bisection_tolerance = 0;
  EXPECT_THROW(t.validate(in), InputError);
  t = quick_options(4, 8, 5);
  t.heuristic.multistart.nlp_top = 0;  // the heuristic's own options too
  EXPECT_THROW(t.validate(in), InputError);
}

// ---------------------------------------------------------------------------------------
// The command.

class TradeoffCli : public test_support::ScratchFixture<TradeoffCli> {
 public:
  static constexpr const char* kScratchName = "tradeoff";

 protected:
  static std::string instance_file(const Instance& in, const std::string& name) {
    return write(name, instance_to_json(in).dump(1));
  }
};

TEST_F(TradeoffCli, AGridBelowTheFeasibleRangeExitsThreeAndSaysSo) {
  const std::string file = instance_file(limited_instance(), "limited.json");
  const std::string out = path("below");
  const auto r = run("tradeoff " + quote(file) + " --t-final 2:3:2 --paper-only --nlp-top 2 --jobs 2 --out " +
                     quote(out));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no grid point has a feasible motion"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("feasible points: 0 of 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shortest feasible cycle: not searched"), std::string::npos) << r.out;
  const json j = json::parse(read_text(fs::path(out) / "tradeoff.json"));
  EXPECT_EQ(j["feasible_points"], 0);
  EXPECT_EQ(j["shortest_feasible"]["searched"], false);
  for (const auto& p : j["grid"]) {
    EXPECT_EQ(p["feasible"], false);
    EXPECT_TRUE(p["energy"].is_null());
    EXPECT_NE(p["status"], "optimal");
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "tradeoff.svg"));
}

TEST_F(TradeoffCli, BadGridsAndABadOutExitTwoBeforeAnySolving) {
  const std::string file = instance_file(limited_instance(), "limited-bad.json");
  const std::string plain_file = write("not-a-folder", "x");
  struct Case {
    std::string args, says;
  };
  const std::vector<Case> cases = {
      {"--t-final 0:4:3", "A must be > 0"},
      {"--t-final -1:4:3", "A must be > 0"},
      {"--t-final 5:4:3", "B must be above A"},
      {"--t-final 4:4:3", "B must be above A"},
      {"--t-final 4:5:1", "N must be at least 2"},
      {"--t-final 0.1:5:3", "at or below phases * min_phase_duration"},
      {"--t-final 0.12:5:3", "at or below phases * min_phase_duration"},
      {"--t-final 4:5", "expected A:B:N"},
      {"--t-final four:5:3", "expected A:B:N"},
      {"", "--t-final"},  // required
      {"--t-final 4:5:3 --bisection-tol 0", "bisection_tolerance"},
      {"--t-final 4:5:3 --nlp-top 0", "nlp_top"},
      {"--t-final 4:5:3 --out " + quote(plain_file), "--out"},
      {"--t-final 4:5:3 --out " + quote(plain_file + "/sub"), "--out"},
  };
  for (const auto& c : cases) {
    const auto r = run("tradeoff " + quote(file) + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("[tradeoff]"), std::string::npos) << c.args << ": solved before refusing";
    EXPECT_LT(r.seconds, 5.0) << c.args;
  }
}

TEST_F(TradeoffCli, OutWritesJsonCsvAndSvgAndProgressGoesToStderrUnlessQuiet) {
  const Instance in = unlimited_instance();
  const std::string file = instance_file(in, "unlimited.json");
  const std::string out = path("curve/nested");  // created
  const std::string args = "tradeoff " + quote(file) + " --t-final 4:6:3 --paper-only --nlp-top 3 --jobs 2 " +
                           "--bisection-tol 0.1 --out " + quote(out);
  const auto r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* line : {"point 1/3 t_final 6.0000 s", "point 2/3 t_final 5.0000 s", "point 3/3 t_final 4.0000 s"})
    EXPECT_NE(r.err.find(std::string("[tradeoff] ") + line), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("feasible points: 3 of 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shortest feasible cycle: t_final"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the floor phases * min_phase_duration"), std::string::npos) << r.out;

  const json j = json::parse(read_text(fs::path(out) / "tradeoff.json"));
  EXPECT_EQ(j["instance"], in.name);
  EXPECT_EQ(j["options"]["t_final"], "4:6:3");
  EXPECT_EQ(j["options"]["heuristic"]["nlp_top"], 3);
  EXPECT_EQ(j["grid"].size(), 3u);
  EXPECT_EQ(j["feasible_points"], 3);
  for (const auto& p : j["grid"]) {
    EXPECT_TRUE(p["energy"].is_number());
    EXPECT_EQ(p["peak_torque"].size(), 2u);
    EXPECT_TRUE(p["torque_limit_share"][0].is_null());  // no limits
  }
  EXPECT_EQ(j["shortest_feasible"]["lower_is_floor"], true);
  const std::string csv = read_text(fs::path(out) / "tradeoff.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(1 + 3 + j["steps"].size()));
  EXPECT_NE(csv.find("\nstep_down,"), std::string::npos) << csv;
  if (std::system("gnuplot --version >/dev/null 2>&1") == 0) {
    const std::string svg = read_text(fs::path(out) / "tradeoff.svg");
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("shortest feasible T"), std::string::npos);
  }
  // --no-plots: no figure, and none left from the run before.
  const auto np = run(args + " --no-plots --quiet");
  ASSERT_EQ(np.code, 0) << np.err;
  EXPECT_EQ(np.err, "");  // --quiet: no progress
  EXPECT_NE(np.out.find("feasible points: 3 of 3"), std::string::npos);  // the table stays
  EXPECT_FALSE(fs::exists(fs::path(out) / "tradeoff.svg"));
}

}  // namespace
}  // namespace multigoal
