// Generated instance families (src/model/instance_families.hpp): every generated instance is
// read back through the instance file reader, and its geometry is checked against closed
// forms (lattice distances and angles, ring radius and chords), the usable annulus, the
// minimum spacing, and the t_final rule against the paper's own instances.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "model/instance_families.hpp"
#include "model/robot_model.hpp"
#include "solve/fixed_order_solver.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// Writes the generated file and reads it with the ordinary reader.
Instance round_trip(const FamilySpec& spec) {
  const Instance generated = generate_instance(spec);
  const fs::path path = fs::temp_directory_path() / ("multigoal-family-" + generated.name + ".json");
  {
    std::ofstream out(path);
    out << generated_instance_json(generated, spec).dump(1);
  }
  const Instance read = load_instance(path.string());
  fs::remove(path);
  return read;
}

// What every family promises, checked on the instance as read from its file.
void expect_family_contract(const FamilySpec& spec, const Instance& in) {
  ASSERT_EQ(static_cast<long long>(in.waypoints.size()), spec.waypoint_count()) << in.name;
  const RobotModel robot{RobotParams{}};
  for (const auto& w : in.waypoints) {
    const double r = std::hypot(w.p[0], w.p[1]);
    EXPECT_GE(r, robot.min_reach() + kReachMargin) << in.name << " waypoint " << w.id;
    EXPECT_LE(r, robot.max_reach() - kReachMargin) << in.name << " waypoint " << w.id;
    EXPECT_GE(dist(w.p, in.start), spec.min_spacing) << in.name << " waypoint " << w.id;
    EXPECT_GE(dist(w.p, in.goal), spec.min_spacing) << in.name << " waypoint " << w.id;
    for (const auto& v : in.waypoints) {
      if (v.id < w.id) {
        EXPECT_GE(dist(w.p, v.p), spec.min_spacing) << in.name << " waypoints " << v.id << ", " << w.id;
      }
    }
  }
  ASSERT_EQ(in.reference_orders.count("generator"), 1u);
  EXPECT_GT(in.t_final, 0.0);
  EXPECT_EQ(std::fmod(in.t_final, 0.5), 0.0) << "t_final is a multiple of 0.5 s";
  EXPECT_GE(in.t_final, in.waypoints.size() / 3.0);
}

FamilySpec spec_of(Family f, std::uint64_t seed) {
  FamilySpec s;
  s.family = f;
  s.seed = seed;
  return s;
}

TEST(InstanceFamilies, EveryFamilyKeepsItsPromisesOverSeedsAndSizes) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    FamilySpec lattice = spec_of(Family::Lattice, seed);
    lattice.rows = 5, lattice.cols = 8, lattice.noise = 0.005;
    FamilySpec lines = spec_of(Family::Lines, seed);
    lines.lines = 5, lines.points_per_line = 8, lines.spread = 0.3, lines.noise = 0.002;
    FamilySpec random = spec_of(Family::Random, seed);
    random.points = 40, random.min_spacing = 0.08;
    FamilySpec ring = spec_of(Family::Ring, seed);
    ring.points = 24, ring.radius = 0.35, ring.noise = 0.003;
    for (const FamilySpec& s : {lattice, lines, random, ring}) expect_family_contract(s, round_trip(s));
  }
}

TEST(InstanceFamilies, SameSeedSameInstanceOtherSeedOtherInstance) {
  for (Family f : {Family::Lines, Family::Random}) {
    const auto a = instance_to_json(generate_instance(spec_of(f, 7)));
    EXPECT_EQ(a, instance_to_json(generate_instance(spec_of(f, 7))));
    auto b = instance_to_json(generate_instance(spec_of(f, 8)));
    EXPECT_NE(a["waypoints"], b["waypoints"]) << to_string(f);
  }
  FamilySpec noisy = spec_of(Family::Lattice, 1);
  noisy.noise = 0.01;
  FamilySpec other = noisy;
  other.seed = 2;
  EXPECT_NE(instance_to_json(generate_instance(noisy))["waypoints"], instance_to_json(generate_instance(other))["waypoints"]);
}

TEST(InstanceFamilies, LatticeIsASquareGridRotatedAboutItsCentreVisitedRowByRow) {
  FamilySpec s = spec_of(Family::Lattice, 1);
  s.rows = 3, s.cols = 4, s.spacing = 0.12, s.rotation_deg = 30.0, s.centre = {0.1, 0.9};
  const Instance in = round_trip(s);
  // The generator order is a snake: consecutive visits are grid neighbours.
  const auto& order = in.reference_orders.at("generator");
  for (std::size_t k = 1; k < order.size(); ++k)
    EXPECT_NEAR(dist(in.waypoints[in.index_of(order[k - 1])].p, in.waypoints[in.index_of(order[k])].p), s.spacing, 1e-12);
  // First row runs along the rotated x axis.
  const Vec2 a = in.waypoints[0].p, b = in.waypoints[1].p;
  EXPECT_NEAR(std::atan2(b[1] - a[1], b[0] - a[0]), 30.0 * kPi / 180.0, 1e-12);
  // The grid is centred: the mean of the points is the centre.
  double mx = 0, my = 0;
  for (const auto& w : in.waypoints) mx += w.p[0] / 12, my += w.p[1] / 12;
  EXPECT_NEAR(mx, 0.1, 1e-12);
  EXPECT_NEAR(my, 0.9, 1e-12);
}

TEST(InstanceFamilies, RingPointsLieOnTheCircleOneChordApart) {
  FamilySpec s = spec_of(Family::Ring, 1);
  s.points = 10, s.radius = 0.3, s.centre = {-0.2, 1.0};
  const Instance in = round_trip(s);
  for (std::size_t k = 0; k < in.waypoints.size(); ++k) {
    EXPECT_NEAR(dist(in.waypoints[k].p, s.centre), 0.3, 1e-12);
    EXPECT_NEAR(dist(in.waypoints[k].p, in.waypoints[(k + 1) % 10].p), 2 * 0.3 * std::sin(kPi / 10), 1e-12);
  }
}

TEST(InstanceFamilies, RandomPointsAreUniformByAreaInTheAnnulusSector) {
  // Half the annulus' area lies inside r_mid = sqrt((r_min^2 + r_max^2) / 2); radii drawn
  // uniformly instead of by area would put about 63% of the points there.
  int inside = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    FamilySpec s = spec_of(Family::Random, seed);
    s.points = 200, s.min_spacing = 1e-6, s.r_min = 0.4, s.r_max = 1.4, s.angle_min_deg = 10, s.angle_max_deg = 170;
    const Instance in = generate_instance(s);
    for (const auto& w : in.waypoints) {
      const double r = std::hypot(w.p[0], w.p[1]), a = std::atan2(w.p[1], w.p[0]) * 180 / kPi;
      EXPECT_GE(r, 0.4);
      EXPECT_LE(r, 1.4);
      EXPECT_GE(a, 10.0);
      EXPECT_LE(a, 170.0);
      inside += r < std::sqrt((0.16 + 1.96) / 2);
      ++total;
    }
  }
  EXPECT_NEAR(static_cast<double>(inside) / total, 0.5, 0.06);  // 1000 points: sd 0.016
}

TEST(InstanceFamilies, TFinalRuleGivesThePapersFinalTimes) {
  for (const char* name : {"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12", "LAT-18"}) {
    const Instance in = load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/" + name + ".json");
    EXPECT_EQ(rule_t_final(in.start, in.goal, in.waypoints), in.t_final) << name;
  }
}

TEST(InstanceFamilies, TFinalRuleOnAStraightRow) {
  // Points on the x axis between start and goal: the nearest-neighbour path is the
  // segment, of length |goal - start|.
  std::vector<Waypoint> w;
  for (int k = 1; k <= 9; ++k) w.push_back({k, {0.5 + 0.1 * k, 0.0}});
  EXPECT_EQ(rule_t_final({0.5, 0.0}, {1.5, 0.0}, w), 3.0);  // N/3 = 3 beats 1.4 * 1.0
  const std::vector<Waypoint> few{{1, {0.6, 0.0}}, {2, {1.0, 0.0}}, {3, {1.4, 0.0}}};
  EXPECT_EQ(rule_t_final({0.2, 0.0}, {1.8, 0.0}, few), 2.5);  // 1.4 * 1.6 = 2.24, rounded up
}

TEST(InstanceFamilies, ImpossibleParametersAreRefusedNamingWhatToChange) {
  auto message = [](const FamilySpec& s) {
    try {
      generate_instance(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  FamilySpec big = spec_of(Family::Lattice, 1);
  big.rows = 10, big.cols = 10, big.spacing = 0.3;
  EXPECT_NE(message(big).find("outside the usable reach"), std::string::npos) << message(big);
  EXPECT_NE(message(big).find("spacing"), std::string::npos);
  FamilySpec crowded = spec_of(Family::Random, 1);
  crowded.points = 200, crowded.min_spacing = 0.3;
  EXPECT_NE(message(crowded).find("min_spacing"), std::string::npos) << message(crowded);
  FamilySpec dense = spec_of(Family::Ring, 1);
  dense.points = 50, dense.radius = 0.1;
  EXPECT_NE(message(dense).find("radius"), std::string::npos) << message(dense);
  FamilySpec on_start = spec_of(Family::Lattice, 1);
  on_start.rows = on_start.cols = 1, on_start.centre = on_start.start;
  EXPECT_NE(message(on_start).find("start"), std::string::npos) << message(on_start);
  FamilySpec annulus = spec_of(Family::Random, 1);
  annulus.r_max = 2.0;
  EXPECT_NE(message(annulus).find("r_max"), std::string::npos) << message(annulus);
  FamilySpec huge = spec_of(Family::Lattice, 1);
  huge.rows = huge.cols = 100000;
  EXPECT_NE(message(huge).find("at most"), std::string::npos) << message(huge);
}

TEST(InstanceFamilies, SpecJsonRoundTripsAndRefusesKeysOfOtherFamilies) {
  FamilySpec s = spec_of(Family::Lines, 9);
  s.lines = 2, s.points_per_line = 5, s.noise = 0.01, s.centre = {0.3, 0.7};
  const nlohmann::json j = family_spec_to_json(s);
  EXPECT_EQ(family_spec_to_json(family_spec_from_json(j)), j);
  EXPECT_FALSE(j.contains("rows"));
  for (const char* bad : {R"({"family": "lines", "rows": 3})", R"({"family": "ring", "radius": "big"})",
                          R"({"family": "hexagon"})", R"({"points": 3})", R"({"family": "random", "points": -4})"}) {
    EXPECT_THROW(family_spec_from_json(nlohmann::json::parse(bad)), InputError) << bad;
  }
}

TEST(InstanceFamilies, AGeneratedInstanceSolvesInItsGeneratorOrder) {
  FamilySpec s = spec_of(Family::Lattice, 1);
  s.rows = 2, s.cols = 3, s.spacing = 0.15;
  const Instance in = generate_instance(s);
  const Result r = solve_fixed_order(in, in.reference_orders.at("generator"), FixedOrderOptions{});
  EXPECT_TRUE(has_solution(r.status)) << to_string(r.status);
}

}  // namespace
