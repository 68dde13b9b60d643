#include "model/instance.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include "base/known_keys.hpp"
#include "base/number_format.hpp"

// Validation rules beyond "right type, finite, present" (docs/formats.md, Instance):
//  - name is optional; a missing name becomes the file stem in load_instance and
//    "unnamed" in instance_from_json. A present name must be a non-empty string.
//  - robot is optional and so is each of its keys (defaults of RobotParams): l1 l2 m1 m2
//    r1 r2 I1 I2, gravity, friction {viscous, coulomb, coulomb_smoothing} and limits
//    {torque, speed, position}, each of these sub-keys optional too.
//  - unknown keys are rejected everywhere: at the top level, inside robot, robot.friction,
//    robot.limits and each waypoint, with the closest known key suggested when one is
//    within edit distance 2. A typo such as "L1" or "torqe" would otherwise silently
//    run with the default physics or without a limit. The top level also accepts the
//    keys that files of this repository carry but the reader ignores: source and
//    description (free text) and generator (the family spec of a generated instance).
//  - lengths, masses and inertias must be > 0 (positive inertias keep M(q) positive
//    definite); r_i must lie in (0, l_i].
//  - gravity must be >= 0 (it acts along -y; 0 is the horizontal arm); friction
//    viscous[i] and coulomb[i] >= 0, coulomb_smoothing > 0.
//  - limits.torque[i] and limits.speed[i] must be > 0; limits.position is
//    [[lo1, hi1], [lo2, hi2]] with lo_i < hi_i, absolute angles (no wrapping). Every
//    limit is finite when present; an absent one is infinite.
//  - waypoint ids are integers (any int), unique.
//  - start, goal and every waypoint must be reachable (RobotModel::reachable).
//  - with position limits, the start must have a configuration within them on the
//    instance's elbow branch (start_configuration), and the goal and every waypoint one
//    on either branch (RobotModel::configurations_within_limits).
//  - two waypoints closer than kCoincidenceTolerance are rejected, and so is a
//    waypoint that close to the start or the goal: such a waypoint is almost surely a
//    data error, and it would give a zero-length leg whose turning angle (used by the
//    heuristic) is undefined. start == goal is allowed: a closed tour is meaningful.
//  - reference orders must be permutations of the waypoint ids.

namespace multigoal {

namespace {

using nlohmann::json;

constexpr double kCoincidenceTolerance = 1e-9;  // [m]

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InputError(field + ": " + what);
}

std::string format_point(const Vec2& p) {
  return "(" + format_number(p[0]) + ", " + format_number(p[1]) + ")";
}

// The offending value as the user wrote it; dump() would print inf as null.
std::string describe(const json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>()))
    return format_number(value.get<double>());
  std::string text = value.dump();
  if (text.size() > 60) {
    // Cut at a character boundary, so that the message stays valid UTF-8 (a JSON report
    // of it would otherwise throw).
    std::size_t cut = 57;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    text = text.substr(0, cut) + "...";
  }
  return text;
}

std::string type_error(const char* expected, const json& value) {
  return std::string("expected ") + expected + ", got " + describe(value);
}

const json* find_key(const json& object, const char* key) {
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const json& require_key(const json& object, const char* key, const std::string& field) {
  const json* value = find_key(object, key);
  if (!value) fail(field, "missing (required)");
  return *value;
}

double read_number(const json& value, const std::string& field) {
  if (!value.is_number()) fail(field, type_error("a number", value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) fail(field, "must be finite, got " + describe(value));
  return x;
}

int read_int(const json& value, const std::string& field) {
  if (value.is_number_integer()) {
    // nlohmann stores non-negative integers as unsigned, negative ones as signed.
    if (value.is_number_unsigned()) {
      const auto u = value.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
        return static_cast<int>(u);
    } else {
      const auto i = value.get<std::int64_t>();
      if (i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max())
        return static_cast<int>(i);
    }
    fail(field, "integer out of range, got " + describe(value));
  }
  fail(field, type_error("an integer", value));
}

Vec2 read_point(const json& value, const std::string& field) {
  if (!value.is_array() || value.size() != 2)
    fail(field, type_error("an array [x, y] of two numbers", value));
  return {read_number(value[0], field + "[0]"), read_number(value[1], field + "[1]")};
}

// [a, b]: an array of two numbers, each finite.
Vec2 read_pair(const json& value, const std::string& field, const char* shape) {
  if (!value.is_array() || value.size() != 2)
    fail(field, type_error(shape, value));
  return {read_number(value[0], field + "[0]"), read_number(value[1], field + "[1]")};
}

Vec2 read_pair_at_least(const json& value, const std::string& field, const char* shape,
                        double bound, bool strict) {
  const Vec2 v = read_pair(value, field, shape);
  for (int i = 0; i < 2; ++i)
    if (strict ? !(v[i] > bound) : !(v[i] >= bound))
      fail(field + "[" + std::to_string(i) + "]", std::string("must be ") + (strict ? "> " : ">= ") +
                                                      format_number(bound) + ", got " +
                                                      format_number(v[i]));
  return v;
}

Friction read_friction(const json& value) {
  const std::string field = "robot.friction";
  if (!value.is_object()) fail(field, type_error("an object", value));
  reject_unknown_keys(value, {"viscous", "coulomb", "coulomb_smoothing"}, field + ".");
  Friction friction;
  if (const json* v = find_key(value, "viscous"))
    friction.viscous = read_pair_at_least(*v, field + ".viscous", "an array [b1, b2] of two numbers",
                                          0.0, false);
  if (const json* v = find_key(value, "coulomb"))
    friction.coulomb = read_pair_at_least(*v, field + ".coulomb", "an array [c1, c2] of two numbers",
                                          0.0, false);
  if (const json* v = find_key(value, "coulomb_smoothing")) {
    friction.coulomb_smoothing = read_number(*v, field + ".coulomb_smoothing");
    if (!(friction.coulomb_smoothing > 0.0))
      fail(field + ".coulomb_smoothing",
           "must be > 0, got " + format_number(friction.coulomb_smoothing));
  }
  return friction;
}

JointLimits read_limits(const json& value) {
  const std::string field = "robot.limits";
  if (!value.is_object()) fail(field, type_error("an object", value));
  reject_unknown_keys(value, {"torque", "speed", "position"}, field + ".");
  JointLimits limits;
  if (const json* v = find_key(value, "torque"))
    limits.torque = read_pair_at_least(*v, field + ".torque", "an array [t1, t2] of two numbers",
                                       0.0, true);
  if (const json* v = find_key(value, "speed"))
    limits.speed = read_pair_at_least(*v, field + ".speed", "an array [v1, v2] of two numbers",
                                      0.0, true);
  if (const json* v = find_key(value, "position")) {
    const std::string position = field + ".position";
    const char* shape = "an array [[lo1, hi1], [lo2, hi2]] of two arrays of two numbers";
    if (!v->is_array() || v->size() != 2) fail(position, type_error(shape, *v));
    for (int i = 0; i < 2; ++i) {
      const std::string joint = position + "[" + std::to_string(i) + "]";
      const Vec2 range = read_pair((*v)[i], joint, "an array [lo, hi] of two numbers");
      if (!(range[0] < range[1]))
        fail(joint, "must have lo < hi, got [" + format_number(range[0]) + ", " +
                        format_number(range[1]) + "]");
      // The reachable configurations are enumerated turn by turn within the range, so a
      // range of millions of turns would never finish; no joint turns that far.
      constexpr double kMostAngle = 8.0 * M_PI;
      if (std::abs(range[0]) > kMostAngle || std::abs(range[1]) > kMostAngle)
        fail(joint, "must lie within [-8 pi, 8 pi] rad (four turns either way), got [" + format_number(range[0]) +
                        ", " + format_number(range[1]) + "]");
      limits.position_lower[i] = range[0];
      limits.position_upper[i] = range[1];
    }
  }
  return limits;
}

RobotParams read_robot(const json& value) {
  if (!value.is_object()) fail("robot", type_error("an object", value));
  RobotParams robot;
  struct Parameter {
    const char* key;
    double* target;
  };
  const Parameter parameters[] = {
      {"l1", &robot.l1}, {"l2", &robot.l2}, {"m1", &robot.m1}, {"m2", &robot.m2},
      {"r1", &robot.r1}, {"r2", &robot.r2}, {"I1", &robot.I1}, {"I2", &robot.I2},
  };
  reject_unknown_keys(value,
                      {"l1", "l2", "m1", "m2", "r1", "r2", "I1", "I2", "gravity", "friction",
                       "limits"},
                      "robot.");
  for (const auto& p : parameters) {
    const std::string field = std::string("robot.") + p.key;
    if (const json* v = find_key(value, p.key)) *p.target = read_number(*v, field);
    if (*p.target <= 0.0) fail(field, "must be > 0, got " + format_number(*p.target));
  }
  if (robot.r1 > robot.l1)
    fail("robot.r1", "must be in (0, l1] = (0, " + format_number(robot.l1) + "], got " +
                         format_number(robot.r1));
  if (robot.r2 > robot.l2)
    fail("robot.r2", "must be in (0, l2] = (0, " + format_number(robot.l2) + "], got " +
                         format_number(robot.r2));
  if (const json* v = find_key(value, "gravity")) {
    robot.gravity = read_number(*v, "robot.gravity");
    if (!(robot.gravity >= 0.0))
      fail("robot.gravity", "must be >= 0 (it acts along -y), got " + format_number(robot.gravity));
  }
  if (const json* v = find_key(value, "friction")) robot.friction = read_friction(*v);
  if (const json* v = find_key(value, "limits")) robot.limits = read_limits(*v);
  return robot;
}

Elbow read_elbow(const json& value) {
  if (!value.is_string()) fail("elbow", type_error("\"down\" or \"up\"", value));
  const auto text = value.get<std::string>();
  if (text == "down") return Elbow::Down;
  if (text == "up") return Elbow::Up;
  fail("elbow", "expected \"down\" or \"up\", got " + describe(value));
}

std::string waypoint_label(std::size_t index, int id) {
  return "waypoints[" + std::to_string(index) + "] (id " + std::to_string(id) + ")";
}

void check_reachable(const RobotModel& model, const Vec2& p, const std::string& label) {
  if (model.reachable(p)) return;
  throw InputError(label + " at " + format_point(p) + " is out of reach: distance " +
                   format_number(std::hypot(p[0], p[1])) + " not in [" +
                   format_number(model.min_reach()) + ", " + format_number(model.max_reach()) +
                   "]");
}

bool coincide(const Vec2& a, const Vec2& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]) <= kCoincidenceTolerance;
}

std::vector<Waypoint> read_waypoints(const json& value) {
  if (!value.is_array()) fail("waypoints", type_error("an array", value));
  if (value.empty()) fail("waypoints", "must not be empty");
  std::vector<Waypoint> waypoints;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string field = "waypoints[" + std::to_string(i) + "]";
    const json& w = value[i];
    if (!w.is_object()) fail(field, type_error("an object {\"id\", \"x\", \"y\"}", w));
    reject_unknown_keys(w, {"id", "x", "y"}, field + ".");
    Waypoint waypoint;
    waypoint.id = read_int(require_key(w, "id", field + ".id"), field + ".id");
    waypoint.p = {read_number(require_key(w, "x", field + ".x"), field + ".x"),
                  read_number(require_key(w, "y", field + ".y"), field + ".y")};
    waypoints.push_back(waypoint);
  }
  return waypoints;
}

std::string format_position_limits(const JointLimits& limits) {
  return "q1 in [" + format_number(limits.position_lower[0]) + ", " +
         format_number(limits.position_upper[0]) + "], q2 in [" +
         format_number(limits.position_lower[1]) + ", " + format_number(limits.position_upper[1]) +
         "]";
}

// Whether configuration c of the point p lies on the given elbow branch. At full stretch
// both branches are one configuration, which configurations_within_limits lists once
// (as Down): it is on either branch.
bool on_branch(const RobotModel& model, const Vec2& p, const RobotModel::Configuration& c,
               Elbow elbow) {
  if (c.elbow == elbow) return true;
  const auto down = model.inverse_kinematics(p, Elbow::Down);
  return down && (*down)[1] == 0.0;
}

// The start's configurations within the position limits on the instance's branch. Throws
// InputError naming the start when there is none.
std::vector<Vec2> start_configurations(const RobotModel& model, const Instance& instance) {
  const auto all = model.configurations_within_limits(instance.start);
  std::vector<Vec2> on;
  for (const auto& c : all)
    if (on_branch(model, instance.start, c, instance.elbow)) on.push_back(c.q);
  if (!on.empty()) return on;
  const JointLimits& limits = instance.robot.limits;
  const Elbow other = instance.elbow == Elbow::Down ? Elbow::Up : Elbow::Down;
  if (!all.empty())
    fail("start", std::string("no configuration on the \"") + to_string(instance.elbow) +
                      "\" branch within robot.limits.position (the \"" + to_string(other) +
                      "\" branch fits; set \"elbow\": \"" + to_string(other) + "\"); start at " +
                      format_point(instance.start) + ", " + format_position_limits(limits));
  fail("start", "no configuration within robot.limits.position on either elbow branch; start at " +
                    format_point(instance.start) + ", " + format_position_limits(limits));
}

void check_within_position_limits(const RobotModel& model, const Vec2& p,
                                  const std::string& label) {
  if (!model.configurations_within_limits(p).empty()) return;
  throw InputError(label + " at " + format_point(p) +
                   ": no configuration within robot.limits.position on either elbow branch (" +
                   format_position_limits(model.params().limits) + ")");
}

void check_geometry(const Instance& instance) {
  const RobotModel model(instance.robot);
  const bool position_limits = instance.robot.limits.has_position();
  check_reachable(model, instance.start, "start");
  if (position_limits) start_configurations(model, instance);
  check_reachable(model, instance.goal, "goal");
  if (position_limits) check_within_position_limits(model, instance.goal, "goal");
  const auto& w = instance.waypoints;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string label = waypoint_label(i, w[i].id);
    check_reachable(model, w[i].p, label);
    if (position_limits) check_within_position_limits(model, w[i].p, label);
    for (std::size_t k = 0; k < i; ++k) {
      if (w[k].id == w[i].id)
        fail(label, "duplicate waypoint id " + std::to_string(w[i].id) + " (also waypoints[" +
                        std::to_string(k) + "])");
      if (coincide(w[k].p, w[i].p))
        fail(label, "at " + format_point(w[i].p) + " coincides with " + waypoint_label(k, w[k].id) +
                        " (closer than 1e-9 m)");
    }
    if (coincide(w[i].p, instance.start))
      fail(label, "at " + format_point(w[i].p) + " coincides with start (closer than 1e-9 m)");
    if (coincide(w[i].p, instance.goal))
      fail(label, "at " + format_point(w[i].p) + " coincides with goal (closer than 1e-9 m)");
  }
}

std::map<std::string, std::vector<int>> read_reference_orders(const json& value,
                                                              const Instance& instance) {
  if (!value.is_object()) fail("reference_orders", type_error("an object", value));
  std::map<std::string, std::vector<int>> orders;
  for (auto it = value.begin(); it != value.end(); ++it) {
    const std::string field = "reference_orders." + it.key();
    if (!it->is_array()) fail(field, type_error("an array of waypoint ids", *it));
    std::vector<int> order;
    for (std::size_t k = 0; k < it->size(); ++k)
      order.push_back(read_int((*it)[k], field + "[" + std::to_string(k) + "]"));
    try {
      check_visit_order(instance, order);
    } catch (const InputError& e) {
      fail(field, e.what());
    }
    orders[it.key()] = order;
  }
  return orders;
}

}  // namespace

Instance instance_restricted_to(const Instance& instance, const std::vector<int>& ids) {
  Instance sub = instance;
  sub.reference_orders.clear();
  sub.waypoints.clear();
  for (const Waypoint& w : instance.waypoints)
    if (std::find(ids.begin(), ids.end(), w.id) != ids.end()) sub.waypoints.push_back(w);
  return sub;
}

int Instance::index_of(int id) const {
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    if (waypoints[i].id == id) return static_cast<int>(i);
  return -1;
}

Instance instance_from_json(const json& j) {
  if (!j.is_object()) fail("instance", type_error("a JSON object", j));
  Instance instance;
  // source, description and generator are carried by files of this repository and ignored.
  reject_unknown_keys(j,
                      {"name", "source", "description", "robot", "start", "goal", "elbow",
                       "t_final", "waypoints", "reference_orders", "generator"},
                      "");

  instance.name = "unnamed";
  if (const json* name = find_key(j, "name")) {
    if (!name->is_string()) fail("name", type_error("a string", *name));
    instance.name = name->get<std::string>();
    if (instance.name.empty()) fail("name", "must not be empty");
  }
  if (const json* robot = find_key(j, "robot")) instance.robot = read_robot(*robot);
  instance.start = read_point(require_key(j, "start", "start"), "start");
  instance.goal = read_point(require_key(j, "goal", "goal"), "goal");
  if (const json* elbow = find_key(j, "elbow")) instance.elbow = read_elbow(*elbow);
  instance.t_final = read_number(require_key(j, "t_final", "t_final"), "t_final");
  if (instance.t_final <= 0.0)
    fail("t_final", "must be > 0, got " + format_number(instance.t_final));
  instance.waypoints = read_waypoints(require_key(j, "waypoints", "waypoints"));
  check_geometry(instance);
  if (const json* orders = find_key(j, "reference_orders"))
    instance.reference_orders = read_reference_orders(*orders, instance);
  return instance;
}

Instance load_instance(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError("instance file '" + path + "' is a directory");
  std::ifstream in(path);
  if (!in) throw InputError("cannot open instance file '" + path + "': " + std::strerror(errno));
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    // parse_error for bad or truncated text, out_of_range for numbers like 1e999.
    throw InputError("instance file '" + path + "' is not valid JSON: " + e.what());
  }
  if (j.is_object() && !j.contains("name")) j["name"] = fs::path(path).stem().string();
  try {
    return instance_from_json(j);
  } catch (const InputError& e) {
    throw InputError("instance file '" + path + "': " + e.what());
  }
}

json instance_to_json(const Instance& instance) {
  const RobotParams& r = instance.robot;
  json j;
  j["name"] = instance.name;
  j["robot"] = {{"l1", r.l1}, {"l2", r.l2}, {"m1", r.m1}, {"m2", r.m2},
                {"r1", r.r1}, {"r2", r.r2}, {"I1", r.I1}, {"I2", r.I2}};
  // The optional keys only when present, so instances without them round-trip unchanged.
  if (r.gravity != 0.0) j["robot"]["gravity"] = r.gravity;
  const Friction& f = r.friction;
  const bool smoothing_given = f.coulomb_smoothing != Friction{}.coulomb_smoothing;
  if (f.any() || smoothing_given) {
    json friction = json::object();
    if (f.viscous[0] != 0.0 || f.viscous[1] != 0.0) friction["viscous"] = f.viscous;
    const bool coulomb = f.coulomb[0] != 0.0 || f.coulomb[1] != 0.0;
    if (coulomb) friction["coulomb"] = f.coulomb;
    if (coulomb || smoothing_given) friction["coulomb_smoothing"] = f.coulomb_smoothing;
    j["robot"]["friction"] = friction;
  }
  // The reader gives a limit finite on both joints or on neither.
  const JointLimits& l = r.limits;
  if (l.any()) {
    json limits = json::object();
    if (l.has_torque()) limits["torque"] = l.torque;
    if (l.has_speed()) limits["speed"] = l.speed;
    if (l.has_position())
      limits["position"] = {{l.position_lower[0], l.position_upper[0]},
                            {l.position_lower[1], l.position_upper[1]}};
    j["robot"]["limits"] = limits;
  }
  j["start"] = {instance.start[0], instance.start[1]};
  j["goal"] = {instance.goal[0], instance.goal[1]};
  j["elbow"] = to_string(instance.elbow);
  j["t_final"] = instance.t_final;
  json waypoints = json::array();
  for (const auto& w : instance.waypoints)
    waypoints.push_back({{"id", w.id}, {"x", w.p[0]}, {"y", w.p[1]}});
  j["waypoints"] = waypoints;
  if (!instance.reference_orders.empty()) j["reference_orders"] = instance.reference_orders;
  return j;
}

std::string instance_fingerprint(const Instance& instance) {
  json j = instance_to_json(instance);
  j.erase("name");
  j.erase("reference_orders");
  // Keys sorted and numbers in their shortest round-trip form: one text per problem.
  const std::string text = j.dump();
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

Vec2 start_configuration(const Instance& instance) {
  const RobotModel model(instance.robot);
  const auto ik = model.inverse_kinematics(instance.start, instance.elbow);
  if (!ik) check_reachable(model, instance.start, "start");  // throws
  if (!instance.robot.limits.has_position()) return *ik;
  const std::vector<Vec2> candidates = start_configurations(model, instance);
  const auto distance = [&](const Vec2& q) { return std::hypot(q[0] - (*ik)[0], q[1] - (*ik)[1]); };
  return *std::min_element(candidates.begin(), candidates.end(),
                           [&](const Vec2& a, const Vec2& b) { return distance(a) < distance(b); });
}

void check_visit_order(const Instance& instance, const std::vector<int>& order) {
  if (order.size() != instance.waypoints.size())
    throw InputError("visit order has " + std::to_string(order.size()) +
                     " entries, expected one per waypoint (" +
                     std::to_string(instance.waypoints.size()) + ")");
  std::vector<int> seen_at(instance.waypoints.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::string entry = "visit order[" + std::to_string(k) + "]";
    const int index = instance.index_of(order[k]);
    if (index < 0) throw InputError(entry + ": unknown waypoint id " + std::to_string(order[k]));
    if (seen_at[index] >= 0)
      throw InputError(entry + ": waypoint id " + std::to_string(order[k]) +
                       " repeated (also at [" + std::to_string(seen_at[index]) + "])");
    seen_at[index] = static_cast<int>(k);
  }
}

std::string format_order(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

void check_min_phase_duration(const Instance& instance, double min_phase_duration) {
  const int phases = static_cast<int>(instance.waypoints.size()) + 1;
  if (!(min_phase_duration * phases < instance.t_final))
    throw InputError("min_phase_duration (--min-phase) must be below t_final / phases = " +
                     format_number(instance.t_final / phases) + ", got " + format_number(min_phase_duration));
}

}  // namespace multigoal
