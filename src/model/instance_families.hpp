#pragma once
// Generated instance families for benchmarks (`multigoal generate`, bench suites):
//
//   lattice  rows x cols points, `spacing` apart, rotated by `rotation_deg` about `centre`;
//   lines    `lines` straight lines of `points_per_line` points `spacing` apart, each in a
//            random direction through a random point within `spread` of `centre`;
//   random   `points` points uniform (by area) in the annulus r_min <= |p| <= r_max around
//            the shoulder, between the polar angles angle_min_deg and angle_max_deg;
//   ring     `points` points evenly on a circle of `radius` about `centre`, the first at
//            `rotation_deg`.
//
// Every family may add Gaussian `noise` (standard deviation, per coordinate) to each point.
// Every point lies in the usable annulus (the reachable one shrunk by kReachMargin, away
// from the singular rims) and at least `min_spacing` from every other point, the start
// and the goal. Random draws come from a seeded stream, so a spec and its seed give the
// same instance on every machine. Parameters that cannot give such an instance are
// refused with an InputError naming the option; what is generated passes
// instance_from_json (docs/formats.md, Instance).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "model/instance.hpp"

namespace multigoal {

enum class Family { Lattice, Lines, Random, Ring };

const char* to_string(Family family);
// Throws InputError on an unknown name (the message lists the four families).
Family family_from_string(const std::string& name);

// Distance kept from both rims of the reachable annulus [m]: the arm is singular there.
constexpr double kReachMargin = 0.05;

struct FamilySpec {
  Family family = Family::Random;
  std::uint64_t seed = 1;
  std::string name;                  // empty: e.g. "lattice-3x4-seed1"
  // Every family
  Vec2 start{1.0843, 0.459365};      // the paper's start and goal
  Vec2 goal{0.637747, 0.174476};
  Vec2 centre{0.2, 0.8};             // lattice, lines, ring
  double min_spacing = 0.05;         // [m] between any two of waypoints, start, goal
  double noise = 0.0;                // [m] standard deviation of the jitter per coordinate
  double t_final = 0.0;              // [s]; 0: rule_t_final
  // lattice
  int rows = 3, cols = 4;
  double spacing = 0.1;              // lattice: neighbours; lines: along a line [m]
  double rotation_deg = 0.0;         // lattice, ring
  // lines
  int lines = 3, points_per_line = 4;
  double spread = 0.15;              // [m]
  // random, ring
  int points = 10;
  double r_min = 0.4, r_max = 1.4;   // random [m]; with the angles about the paper's region
  double angle_min_deg = 15.0, angle_max_deg = 135.0;  // random
  double radius = 0.3;               // ring [m]

  // Throws InputError naming the option when a value is out of range, or the values do
  // not go together. Only the options of the spec's family are checked.
  void validate() const;
  long long waypoint_count() const;
};
// Every family's options, keyed as in the JSON (family_spec_to_json), with the flags of
// `generate FAMILY`; family has no flag (the subcommand names it). The points (start,
// goal, centre) are "x,y" on the command line and [x, y] in JSON.
const OptionTable<FamilySpec>& family_spec_option_table();
// The keys a family takes, "family" and "seed" first.
std::vector<std::string> family_option_keys(Family family);

// The spec as JSON: "family", "seed" and only the keys that family uses (so a suite or
// a generated file says what was asked and nothing else).
nlohmann::json family_spec_to_json(const FamilySpec& spec);
// Inverse of family_spec_to_json; keys not used by the family are refused (a typo would
// otherwise silently fall back to a default). Throws InputError naming the key.
FamilySpec family_spec_from_json(const nlohmann::json& j);

// Waypoints in generation order, ids 1..n. The instance carries one reference order,
// "generator": the order the points were laid out in (lattice row by row, alternating
// direction; lines one after the other; ring around the circle; random by polar angle).
Instance generate_instance(const FamilySpec& spec);
// instance_to_json plus "generator": family_spec_to_json (a key the reader ignores).
nlohmann::json generated_instance_json(const Instance& instance, const FamilySpec& spec);

// The rule for t_final: max(N / 3 s, 1.4 s/m * L), rounded up to a multiple of 0.5 s, L
// the length of the nearest-neighbour path start -> waypoints -> goal. It gives the
// paper's t_final on all seven paper instances (4 s for 12 waypoints, 6 s for 18): the
// paper's t_final / L ranges from 1.48 to 2.47 s/m there, so the N / 3 term decides, and
// the path term only stretches instances whose points are spread wide.
double rule_t_final(const Vec2& start, const Vec2& goal, const std::vector<Waypoint>& waypoints);

}  // namespace multigoal
