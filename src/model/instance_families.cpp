#include "model/instance_families.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "base/number_format.hpp"

namespace multigoal {

namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
// Larger instances make NLPs of more than 25,000 variables and order searches that stop
// far from converged; nothing in the project is meant for them, so the generator refuses
// instead of producing hour-long solves.
constexpr int kMaxGeneratedWaypoints = 500;
constexpr int kNoiseDraws = 50;      // jitter redrawn per point before giving up
constexpr int kRandomDraws = 5000;   // draws per random point before giving up
constexpr int kLineAttempts = 500;   // placements per line before giving up

// SplitMix64 (Steele, Lea, Flood 2014), written out here because the core must not depend
// on heuristic/ where the heuristic's copy lives. Uniform doubles in (0, 1).
class SeededStream {
 public:
  explicit SeededStream(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) / 9007199254740992.0;  // (k + 0.5) / 2^53
  }
  double normal() {  // Box-Muller; one of the pair is enough here
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * kPi * uniform());
  }

 private:
  std::uint64_t state_;
};

std::string num(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string point_text(const Vec2& p) { return "(" + num(p[0]) + ", " + num(p[1]) + ")"; }

Vec2 rotate(const Vec2& p, double angle_deg) {
  const double a = angle_deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
  return {c * p[0] - s * p[1], s * p[0] + c * p[1]};
}

// The points accepted so far, and why a new one would not be.
class Placer {
 public:
  explicit Placer(const FamilySpec& spec) : spec_(spec) {
    const RobotModel model{RobotParams{}};
    reach_min_ = model.min_reach() + kReachMargin;
    reach_max_ = model.max_reach() - kReachMargin;
  }
  double reach_min() const { return reach_min_; }
  double reach_max() const { return reach_max_; }

  // Empty when p may be added; otherwise what is wrong with it.
  std::string objection(const Vec2& p) const {
    const double r = std::hypot(p[0], p[1]);
    if (!(r >= reach_min_ && r <= reach_max_))
      return "at " + point_text(p) + " is " + num(r) + " m from the shoulder, outside the usable reach [" +
             num(reach_min_) + ", " + num(reach_max_) + "] m";
    const double d = spec_.min_spacing;
    if (distance(p, spec_.start) < d) return "at " + point_text(p) + " is closer than min_spacing " + num(d) + " m to the start";
    if (distance(p, spec_.goal) < d) return "at " + point_text(p) + " is closer than min_spacing " + num(d) + " m to the goal";
    for (std::size_t k = 0; k < points_.size(); ++k)
      if (distance(p, points_[k]) < d)
        return "at " + point_text(p) + " is closer than min_spacing " + num(d) + " m to waypoint " +
               std::to_string(k + 1);
    return {};
  }

  // Adds `nominal` jittered by the spec's noise, redrawing the jitter until the point is
  // acceptable. Returns the objection to the last try when it never was.
  std::string place(const Vec2& nominal, SeededStream& rng) {
    std::string why;
    const int draws = spec_.noise > 0.0 ? kNoiseDraws : 1;
    for (int k = 0; k < draws; ++k) {
      const Vec2 p = spec_.noise > 0.0
                         ? Vec2{nominal[0] + spec_.noise * rng.normal(), nominal[1] + spec_.noise * rng.normal()}
                         : nominal;
      why = objection(p);
      if (why.empty()) {
        points_.push_back(p);
        return {};
      }
    }
    return why;
  }

  void drop_after(std::size_t count) { points_.resize(count); }
  const std::vector<Vec2>& points() const { return points_; }

 private:
  const FamilySpec& spec_;
  double reach_min_ = 0.0, reach_max_ = 0.0;
  std::vector<Vec2> points_;
};

[[noreturn]] void refuse(const FamilySpec& spec, const std::string& what, const std::string& options) {
  throw InputError(std::string("generate ") + to_string(spec.family) + ": " + what + " (change " + options + ")");
}

void lay_out_lattice(const FamilySpec& s, Placer& placer, SeededStream& rng) {
  for (int r = 0; r < s.rows; ++r)
    for (int k = 0; k < s.cols; ++k) {
      const int c = r % 2 == 0 ? k : s.cols - 1 - k;  // row by row, alternating direction
      const Vec2 local{(c - 0.5 * (s.cols - 1)) * s.spacing, (r - 0.5 * (s.rows - 1)) * s.spacing};
      const Vec2 offset = rotate(local, s.rotation_deg);
      const std::string why = placer.place({s.centre[0] + offset[0], s.centre[1] + offset[1]}, rng);
      if (!why.empty())
        refuse(s, "the point of row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + " " + why,
               "spacing, rows, cols, rotation_deg, centre, noise, min_spacing, start or goal");
    }
}

void lay_out_lines(const FamilySpec& s, Placer& placer, SeededStream& rng) {
  for (int line = 0; line < s.lines; ++line) {
    const std::size_t before = placer.points().size();
    std::string why;
    for (int attempt = 0; attempt < kLineAttempts; ++attempt) {
      const double direction = kPi * rng.uniform();
      const double at = 2.0 * kPi * rng.uniform(), from_centre = s.spread * std::sqrt(rng.uniform());
      const Vec2 through{s.centre[0] + from_centre * std::cos(at), s.centre[1] + from_centre * std::sin(at)};
      why.clear();
      for (int k = 0; k < s.points_per_line && why.empty(); ++k) {
        const double along = (k - 0.5 * (s.points_per_line - 1)) * s.spacing;
        why = placer.place({through[0] + along * std::cos(direction), through[1] + along * std::sin(direction)}, rng);
      }
      if (why.empty()) break;
      placer.drop_after(before);
    }
    if (!why.empty())
      refuse(s,
             "line " + std::to_string(line + 1) + " of " + std::to_string(s.lines) + " found no place in " +
                 std::to_string(kLineAttempts) + " attempts; the last try had a point " + why,
             "lines, points_per_line, spacing, spread, centre, noise or min_spacing");
  }
}

void lay_out_random(const FamilySpec& s, Placer& placer, SeededStream& rng) {
  const double a0 = s.angle_min_deg * kPi / 180.0, span = (s.angle_max_deg - s.angle_min_deg) * kPi / 180.0;
  for (int n = 0; n < s.points; ++n) {
    std::string why = "none";
    for (int draw = 0; draw < kRandomDraws && !why.empty(); ++draw) {
      // uniform by area: r^2 uniform in [r_min^2, r_max^2]
      const double r = std::sqrt(s.r_min * s.r_min + rng.uniform() * (s.r_max * s.r_max - s.r_min * s.r_min));
      const double a = a0 + span * rng.uniform();
      why = placer.place({r * std::cos(a), r * std::sin(a)}, rng);
    }
    if (!why.empty())
      refuse(s,
             "placed " + std::to_string(n) + " of " + std::to_string(s.points) + " points; " +
                 std::to_string(kRandomDraws) + " draws for the next all failed, the last one " + why,
             "points, min_spacing, r_min, r_max, angle_min_deg or angle_max_deg");
  }
}

void lay_out_ring(const FamilySpec& s, Placer& placer, SeededStream& rng) {
  for (int k = 0; k < s.points; ++k) {
    const double a = (s.rotation_deg + 360.0 * k / s.points) * kPi / 180.0;
    const std::string why =
        placer.place({s.centre[0] + s.radius * std::cos(a), s.centre[1] + s.radius * std::sin(a)}, rng);
    if (!why.empty())
      refuse(s, "point " + std::to_string(k + 1) + " " + why, "radius, points, centre, noise, min_spacing, start or goal");
  }
}

std::string default_name(const FamilySpec& s) {
  const std::string seed = "-seed" + std::to_string(s.seed);
  switch (s.family) {
    case Family::Lattice: return "lattice-" + std::to_string(s.rows) + "x" + std::to_string(s.cols) + seed;
    case Family::Lines: return "lines-" + std::to_string(s.lines) + "x" + std::to_string(s.points_per_line) + seed;
    case Family::Random: return "random-" + std::to_string(s.points) + seed;
    case Family::Ring: return "ring-" + std::to_string(s.points) + seed;
  }
  return "generated";
}

// ---- JSON ----

[[noreturn]] void bad_key(const std::string& key, const std::string& what) {
  throw InputError("generator key '" + key + "': " + what);
}

double json_number(const json& v, const std::string& key) {
  if (!v.is_number()) bad_key(key, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) bad_key(key, "must be finite");
  return x;
}

int json_int(const json& v, const std::string& key) {
  if (!v.is_number_integer()) bad_key(key, "expected an integer, got " + v.dump());
  const double x = v.get<double>();
  if (x < 0 || x > 1e6) bad_key(key, "out of range [0, 1000000], got " + v.dump());
  return v.get<int>();
}

Vec2 json_point(const json& v, const std::string& key) {
  if (!v.is_array() || v.size() != 2) bad_key(key, "expected [x, y], got " + v.dump());
  return {json_number(v[0], key + "[0]"), json_number(v[1], key + "[1]")};
}

// The options kept as points, by key.
struct PointOption {
  const char* key;
  Vec2 FamilySpec::*member;
};
constexpr PointOption kPointOptions[] = {
    {"start", &FamilySpec::start}, {"goal", &FamilySpec::goal}, {"centre", &FamilySpec::centre}};

// The member of a point option; nullptr for the other keys.
Vec2 FamilySpec::*point_member(const std::string& key) {
  for (const auto& p : kPointOptions)
    if (key == p.key) return p.member;
  return nullptr;
}

std::string point_option_text(const Vec2& p) { return format_number(p[0], 15) + "," + format_number(p[1], 15); }

// "x,y" -> point; throws InputError naming the option.
Vec2 parse_point_option(const std::string& text, const std::string& option) {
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

const OptionTable<FamilySpec>::Entry& option_entry(const std::string& key) {
  for (const auto& e : family_spec_option_table().entries())
    if (e.spec.key == key) return e;
  throw std::out_of_range("no family option '" + key + "'");
}

}  // namespace

const char* to_string(Family family) {
  switch (family) {
    case Family::Lattice: return "lattice";
    case Family::Lines: return "lines";
    case Family::Random: return "random";
    case Family::Ring: return "ring";
  }
  return "?";
}

Family family_from_string(const std::string& name) {
  for (Family f : {Family::Lattice, Family::Lines, Family::Random, Family::Ring})
    if (name == to_string(f)) return f;
  throw InputError("unknown instance family '" + name + "' (expected lattice, lines, random or ring)");
}

const OptionTable<FamilySpec>& family_spec_option_table() {
  using namespace option_range;
  using O = FamilySpec;
  auto point = [](OptionTable<O>& t, const PointOption& p, const char* flag, const std::string& help) {
    Vec2 O::*member = p.member;
    const std::string option = std::string(p.key) + " (" + flag + ")";
    t.custom(
        p.key, flag, [member](const O& s) { return point_option_text(s.*member); },
        [member, option](O& s, const std::string& text) { s.*member = parse_point_option(text, option); }, help);
  };
  static const OptionTable<O> table = [&point] {
    OptionTable<O> t;
    t.choice("family", "", &O::family,
             {{to_string(Family::Lattice), Family::Lattice},
              {to_string(Family::Lines), Family::Lines},
              {to_string(Family::Random), Family::Random},
              {to_string(Family::Ring), Family::Ring}},
             "Instance family")
        .number("seed", "--seed", &O::seed, any(), "Seed of the random draws (placement, noise)")
        .text("name", "--name", &O::name, "Instance name (default: family, size and seed, e.g. lattice-3x4-seed1)");
    point(t, kPointOptions[0], "--start", "Start x,y [m] (default: the paper's)");
    point(t, kPointOptions[1], "--goal", "Goal x,y [m] (default: the paper's)");
    point(t, kPointOptions[2], "--centre", "Centre of the layout x,y [m]");
    t.number("min_spacing", "--min-spacing", &O::min_spacing, closed(1e-6, 1),
             "Least distance between any two points, start and goal included [m]")
        .number("noise", "--noise", &O::noise, closed(0, 0.5),
                "Standard deviation of a Gaussian jitter on each coordinate [m]")
        .number("t_final", "--t-final", &O::t_final, above(0), "Final time [s]",
                "max(N/3 s, 1.4 s/m x nearest-neighbour path length), rounded up to 0.5 s")
        .number("rows", "--rows", &O::rows, at_least(1), "Rows")
        .number("cols", "--cols", &O::cols, at_least(1), "Columns")
        .number("lines", "--lines", &O::lines, at_least(1), "Number of lines")
        .number("points_per_line", "--points-per-line", &O::points_per_line, at_least(2), "Points per line")
        .number("points", "--points", &O::points, at_least(1), "Number of points")
        .number("spacing", "--spacing", &O::spacing, above(0),
                "Distance between neighbours (lattice), or between neighbours on a line (lines) [m], at least "
                "--min-spacing")
        .number("spread", "--spread", &O::spread, closed(0, 2),
                "Each line passes within this distance of the centre [m]")
        .number("r_min", "--r-min", &O::r_min, any(), "Inner radius [m], within the usable reach")
        .number("r_max", "--r-max", &O::r_max, any(), "Outer radius [m], within the usable reach")
        .number("angle_min_deg", "--angle-min-deg", &O::angle_min_deg, any(), "Sector start, polar angle [deg]")
        .number("angle_max_deg", "--angle-max-deg", &O::angle_max_deg, any(),
                "Sector end, polar angle [deg], at most 360 past its start")
        .number("radius", "--radius", &O::radius, above(0), "Radius [m]")
        .number("rotation_deg", "--rotation-deg", &O::rotation_deg, any(),
                "Rotation about the centre (lattice), or polar angle of the first point about it (ring) [deg]");
    return t;
  }();
  return table;
}

std::vector<std::string> family_option_keys(Family f) {
  std::vector<std::string> keys{"family", "seed", "name", "start", "goal", "min_spacing", "noise", "t_final"};
  auto add = [&keys](std::initializer_list<const char*> more) { keys.insert(keys.end(), more.begin(), more.end()); };
  switch (f) {
    case Family::Lattice: add({"centre", "rows", "cols", "spacing", "rotation_deg"}); break;
    case Family::Lines: add({"centre", "lines", "points_per_line", "spacing", "spread"}); break;
    case Family::Random: add({"points", "r_min", "r_max", "angle_min_deg", "angle_max_deg"}); break;
    case Family::Ring: add({"centre", "points", "radius", "rotation_deg"}); break;
  }
  return keys;
}

long long FamilySpec::waypoint_count() const {
  switch (family) {
    case Family::Lattice: return static_cast<long long>(rows) * cols;
    case Family::Lines: return static_cast<long long>(lines) * points_per_line;
    case Family::Random:
    case Family::Ring: return points;
  }
  return 0;
}

void FamilySpec::validate() const {
  const std::string f = std::string("generate ") + to_string(family) + ": ";
  auto require = [&f](bool ok, const std::string& what) {
    if (!ok) throw InputError(f + what);
  };
  auto finite = [](const Vec2& p) { return std::isfinite(p[0]) && std::isfinite(p[1]); };
  require(finite(start) && finite(goal) && finite(centre), "start, goal and centre must be finite");
  // The ranges of the family's options.
  const std::vector<std::string> keys = family_option_keys(family);
  try {
    family_spec_option_table().validate(
        *this, [&keys](const std::string& key) { return std::find(keys.begin(), keys.end(), key) != keys.end(); });
  } catch (const InputError& error) {
    throw InputError(f + error.what());
  }
  switch (family) {
    case Family::Lattice:
    case Family::Lines:
      require(spacing >= min_spacing, "spacing (--spacing) must be >= min_spacing " + num(min_spacing) + " m, got " +
                                          num(spacing));
      break;
    case Family::Random: {
      const RobotModel model{RobotParams{}};
      const double lo = model.min_reach() + kReachMargin, hi = model.max_reach() - kReachMargin;
      require(r_min >= lo && r_max <= hi && r_min < r_max,
              "need " + num(lo) + " <= r_min < r_max <= " + num(hi) + " m (the usable reach), got r_min " +
                  num(r_min) + ", r_max " + num(r_max));
      require(angle_min_deg < angle_max_deg && angle_max_deg - angle_min_deg <= 360.0,
              "need angle_min_deg < angle_max_deg <= angle_min_deg + 360, got " + num(angle_min_deg) + ", " +
                  num(angle_max_deg));
      break;
    }
    case Family::Ring:
      require(points == 1 || 2.0 * radius * std::sin(kPi / points) >= min_spacing,
              "neighbours on the ring are " + num(2.0 * radius * std::sin(kPi / points)) +
                  " m apart, less than min_spacing " + num(min_spacing) + " m (raise radius or lower points)");
      break;
  }
  const long long n = waypoint_count();
  require(n <= kMaxGeneratedWaypoints,
          std::to_string(n) + " waypoints asked for, at most " + std::to_string(kMaxGeneratedWaypoints));
}

double rule_t_final(const Vec2& start, const Vec2& goal, const std::vector<Waypoint>& waypoints) {
  std::vector<bool> visited(waypoints.size(), false);
  Vec2 at = start;
  double length = 0.0;
  for (std::size_t step = 0; step < waypoints.size(); ++step) {
    std::size_t next = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < waypoints.size(); ++k)
      if (!visited[k] && distance(at, waypoints[k].p) < best) best = distance(at, waypoints[k].p), next = k;
    visited[next] = true;
    length += best;
    at = waypoints[next].p;
  }
  length += distance(at, goal);
  const double t = std::max(static_cast<double>(waypoints.size()) / 3.0, 1.4 * length);
  return 0.5 * std::ceil(t / 0.5 - 1e-9);
}

Instance generate_instance(const FamilySpec& spec) {
  spec.validate();
  SeededStream rng(spec.seed);
  Placer placer(spec);
  switch (spec.family) {
    case Family::Lattice: lay_out_lattice(spec, placer, rng); break;
    case Family::Lines: lay_out_lines(spec, placer, rng); break;
    case Family::Random: lay_out_random(spec, placer, rng); break;
    case Family::Ring: lay_out_ring(spec, placer, rng); break;
  }
  Instance instance;
  instance.name = spec.name.empty() ? default_name(spec) : spec.name;
  instance.start = spec.start;
  instance.goal = spec.goal;
  instance.elbow = Elbow::Down;
  const auto& points = placer.points();
  for (std::size_t k = 0; k < points.size(); ++k) instance.waypoints.push_back({static_cast<int>(k) + 1, points[k]});
  instance.t_final = spec.t_final > 0.0 ? spec.t_final : rule_t_final(spec.start, spec.goal, instance.waypoints);

  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 1);
  if (spec.family == Family::Random)
    std::stable_sort(order.begin(), order.end(), [&points](int a, int b) {
      return std::atan2(points[a - 1][1], points[a - 1][0]) < std::atan2(points[b - 1][1], points[b - 1][0]);
    });
  instance.reference_orders["generator"] = order;
  // The reader's own checks (reach, coincidence, ids, start and goal): what is generated
  // is exactly what a file with this content would give.
  return instance_from_json(instance_to_json(instance));
}

json generated_instance_json(const Instance& instance, const FamilySpec& spec) {
  json j = instance_to_json(instance);
  j["generator"] = family_spec_to_json(spec);
  return j;
}

json family_spec_to_json(const FamilySpec& s) {
  const json all = family_spec_option_table().to_json(s);
  json j = json::object();
  for (const std::string& key : family_option_keys(s.family)) {
    if (key == "name" && s.name.empty()) continue;  // the default name is the instance's
    if (const auto point = point_member(key)) j[key] = {(s.*point)[0], (s.*point)[1]};
    else j[key] = all.at(key);
  }
  return j;
}

FamilySpec family_spec_from_json(const json& j) {
  if (!j.is_object()) throw InputError("generator: expected an object, got " + j.dump());
  const auto family = j.find("family");
  if (family == j.end() || !family->is_string()) throw InputError("generator: \"family\" (a string) is required");
  FamilySpec s;
  s.family = family_from_string(family->get<std::string>());
  const std::vector<std::string> allowed = family_option_keys(s.family);
  for (const auto& [key, value] : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
      bad_key(key, std::string("not a parameter of family ") + to_string(s.family) + " (it takes " + list + ")");
    }
    if (key == "family") continue;
    if (key == "seed") {
      if (!value.is_number_unsigned()) bad_key(key, "expected a non-negative integer, got " + value.dump());
      s.seed = value.get<std::uint64_t>();
    } else if (key == "name") {
      if (!value.is_string() || value.get<std::string>().empty()) bad_key(key, "expected a non-empty string");
      s.name = value.get<std::string>();
    } else if (const auto point = point_member(key)) {
      s.*point = json_point(value, key);
    } else {
      std::visit(
          // Structured bindings captured by name: clang before 16 cannot capture them with [&].
          [&, &key = key, &value = value](auto field) {
            using T = std::decay_t<decltype(field)>;
            if constexpr (std::is_same_v<T, int*>) *field = json_int(value, key);
            else if constexpr (std::is_same_v<T, double*>) *field = json_number(value, key);
            else throw std::logic_error("family option '" + key + "' has no JSON reader");
          },
          option_entry(key).field(s));
    }
  }
  s.validate();
  return s;
}

}  // namespace multigoal
