#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "instance_families.hpp"
#include "result.hpp"

namespace multigoal::cli {

namespace {

struct GenerateArgs {
  FamilySpec spec;
  std::string centre, start, goal;  // "x,y"; empty: the spec's default
  std::string out;
};

// "x,y" -> point; throws InputError naming the option.
Vec2 parse_point(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  Vec2 p{};
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    std::size_t used_x = 0, used_y = 0;
    const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
    p = {std::stod(xs, &used_x), std::stod(ys, &used_y)};
    if (used_x != xs.size() || used_y != ys.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw InputError(option + ": expected two numbers x,y (e.g. 0.2,0.8), got '" + text + "'");
  }
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) throw InputError(option + ": must be finite, got '" + text + "'");
  return p;
}

CLI::App* add_family(CLI::App* generate, GenerateArgs& a, Family family, const std::string& description) {
  FamilySpec& s = a.spec;
  CLI::App* f = generate->add_subcommand(to_string(family), description);
  f->allow_extras(false);  // the parent allows them (to name a wrong family), a family does not
  f->add_option("--seed", s.seed, "Seed of the random draws (placement, noise)")->capture_default_str();
  f->add_option("--name", s.name, "Instance name (default: family, size and seed, e.g. lattice-3x4-seed1)");
  f->add_option("--start", a.start, "Start x,y [m] (default: the paper's 1.0843,0.459365)");
  f->add_option("--goal", a.goal, "Goal x,y [m] (default: the paper's 0.637747,0.174476)");
  if (family != Family::Random)
    f->add_option("--centre", a.centre, "Centre of the layout x,y [m] (default 0.2,0.8)");
  f->add_option("--min-spacing", s.min_spacing, "Least distance between any two points, start and goal included [m]")
      ->capture_default_str();
  f->add_option("--noise", s.noise, "Standard deviation of a Gaussian jitter on each coordinate [m]")
      ->capture_default_str();
  f->add_option("--t-final", s.t_final,
                "Final time [s] (0: max(N/3 s, 1.4 s/m x nearest-neighbour path length), rounded up to 0.5 s)")
      ->capture_default_str();
  f->add_option("--out", a.out, "Write the instance here (default: stdout)");
  return f;
}

}  // namespace

Action register_generate(CLI::App& root) {
  auto args = std::make_shared<GenerateArgs>();
  FamilySpec& s = args->spec;
  CLI::App* cmd = root.add_subcommand(
      "generate", "A generated instance (lattice, lines, random, ring): valid, reachable, seeded, with a t_final rule");
  // A family is checked in the action, so that a wrong one gets a message naming it.
  cmd->require_subcommand(0, 1);
  cmd->allow_extras();

  CLI::App* lattice = add_family(cmd, *args, Family::Lattice, "rows x cols points on a square grid");
  lattice->add_option("--rows", s.rows, "Rows")->capture_default_str();
  lattice->add_option("--cols", s.cols, "Columns")->capture_default_str();
  lattice->add_option("--spacing", s.spacing, "Distance between neighbours [m]")->capture_default_str();
  lattice->add_option("--rotation-deg", s.rotation_deg, "Rotation about the centre [deg]")->capture_default_str();

  CLI::App* lines = add_family(cmd, *args, Family::Lines, "Straight lines of evenly spaced points, random directions");
  lines->add_option("--lines", s.lines, "Number of lines")->capture_default_str();
  lines->add_option("--points-per-line", s.points_per_line, "Points per line")->capture_default_str();
  lines->add_option("--spacing", s.spacing, "Distance between neighbours on a line [m]")->capture_default_str();
  lines->add_option("--spread", s.spread, "Each line passes within this distance of the centre [m]")
      ->capture_default_str();

  CLI::App* random = add_family(cmd, *args, Family::Random, "Points uniform in an annulus sector around the shoulder");
  random->add_option("--points", s.points, "Number of points")->capture_default_str();
  random->add_option("--r-min", s.r_min, "Inner radius [m]")->capture_default_str();
  random->add_option("--r-max", s.r_max, "Outer radius [m]")->capture_default_str();
  random->add_option("--angle-min-deg", s.angle_min_deg, "Sector start, polar angle [deg]")->capture_default_str();
  random->add_option("--angle-max-deg", s.angle_max_deg, "Sector end, polar angle [deg]")->capture_default_str();

  CLI::App* ring = add_family(cmd, *args, Family::Ring, "Points evenly on a circle");
  ring->add_option("--points", s.points, "Number of points")->capture_default_str();
  ring->add_option("--radius", s.radius, "Radius [m]")->capture_default_str();
  ring->add_option("--rotation-deg", s.rotation_deg, "Polar angle of the first point about the centre [deg]")
      ->capture_default_str();

  return [args, cmd, lattice, lines, random, ring]() {
    FamilySpec& spec = args->spec;
    if (!(lattice->parsed() || lines->parsed() || random->parsed() || ring->parsed())) {
      const auto extra = cmd->remaining();
      if (extra.empty()) throw InputError("generate: give a family: lattice, lines, random or ring");
      family_from_string(extra.front());  // throws, naming the families
    }
    if (!cmd->remaining().empty()) throw InputError("generate: unexpected argument '" + cmd->remaining().front() + "'");
    spec.family = lattice->parsed() ? Family::Lattice
                  : lines->parsed() ? Family::Lines
                  : random->parsed() ? Family::Random
                  : Family::Ring;
    if (!args->start.empty()) spec.start = parse_point(args->start, "--start");
    if (!args->goal.empty()) spec.goal = parse_point(args->goal, "--goal");
    if (!args->centre.empty()) spec.centre = parse_point(args->centre, "--centre");
    if (!args->out.empty()) check_writable(args->out);
    const Instance instance = generate_instance(spec);
    const nlohmann::json j = generated_instance_json(instance, spec);
    if (args->out.empty()) {
      std::cout << j.dump(1) << '\n';
    } else {
      write_json_file(args->out, j);
      std::printf("%s: %zu waypoints, t_final %g s -> %s\n", instance.name.c_str(), instance.waypoints.size(),
                  instance.t_final, args->out.c_str());
    }
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
