#pragma once
// A problem instance: robot, start, goal, final time and waypoints (docs/formats.md,
// Instance). Validated once, when it is read; everything downstream trusts it.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/input_error.hpp"
#include "model/robot_model.hpp"

namespace multigoal {

struct Waypoint {
  int id;
  Vec2 p;
};

struct Instance {
  std::string name;
  RobotParams robot;
  Vec2 start{};
  Vec2 goal{};
  Elbow elbow = Elbow::Down;  // branch of the start configuration
  double t_final = 0.0;
  std::vector<Waypoint> waypoints;
  std::map<std::string, std::vector<int>> reference_orders;

  // Index into `waypoints` of the waypoint with this id, or -1.
  int index_of(int id) const;
};

// Throws InputError naming the field and the value on anything docs/formats.md, Instance, rules out.
Instance instance_from_json(const nlohmann::json& j);
Instance load_instance(const std::string& path);
nlohmann::json instance_to_json(const Instance& instance);
// What identifies the problem an instance poses: 16 hex digits of a hash (FNV-1a, 64
// bits) of its canonical JSON without the name and the reference orders. Two files that
// differ only in layout, number spelling or key order get the same fingerprint; a changed
// t_final, robot or waypoint gives another.
std::string instance_fingerprint(const Instance& instance);

// The start's joint angles: the configuration on the instance's elbow branch that lies
// within robot.limits.position (of several, the one closest to
// inverse_kinematics(start, elbow)). Without position limits exactly
// inverse_kinematics(start, elbow).value(). Throws InputError when there is none, which
// an instance from instance_from_json never gives.
Vec2 start_configuration(const Instance& instance);

// The instance with only the waypoints whose ids are listed (same robot, start, goal,
// final time and elbow; no reference orders). A motion through all of the instance's
// waypoints passes through these too, which is what the tree's bounds rest on.
Instance instance_restricted_to(const Instance& instance, const std::vector<int>& ids);

// Throws InputError unless `order` is a permutation of the instance's waypoint ids.
void check_visit_order(const Instance& instance, const std::vector<int>& order);
// Waypoint ids separated by spaces ("12 11 10"), for logs and summaries.
std::string format_order(const std::vector<int>& order);

// Throws InputError unless every phase of `instance` fits min_phase_duration.
void check_min_phase_duration(const Instance& instance, double min_phase_duration);

}  // namespace multigoal
