#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "model/instance.hpp"
#include "solve/result.hpp"

namespace multigoal {
namespace {

using nlohmann::json;

const std::string kInstancesDir = MULTIGOAL_INSTANCES_DIR;

// A small valid instance; each bad-input case below breaks one thing in it.
json valid_instance() {
  return json::parse(R"({
    "name": "tiny",
    "start": [1.0843, 0.459365],
    "goal": [0.637747, 0.174476],
    "t_final": 4.0,
    "waypoints": [
      {"id": 1, "x": 0.455718, "y": 0.660622},
      {"id": 2, "x": 0.472266, "y": 0.616427},
      {"id": 3, "x": 0.510878, "y": 0.513305}
    ],
    "reference_orders": {"mine": [3, 1, 2]}
  })");
}

// what() of the InputError `action` throws; a failure if it throws nothing or another type.
std::string input_error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return "";
}

bool same_instance(const Instance& a, const Instance& b) {
  const RobotParams &ra = a.robot, &rb = b.robot;
  const JointLimits &la = ra.limits, &lb = rb.limits;
  const bool same_robot = ra.l1 == rb.l1 && ra.l2 == rb.l2 && ra.m1 == rb.m1 && ra.m2 == rb.m2 &&
                          ra.r1 == rb.r1 && ra.r2 == rb.r2 && ra.I1 == rb.I1 && ra.I2 == rb.I2 &&
                          ra.gravity == rb.gravity && ra.friction.viscous == rb.friction.viscous &&
                          ra.friction.coulomb == rb.friction.coulomb &&
                          ra.friction.coulomb_smoothing == rb.friction.coulomb_smoothing &&
                          la.torque == lb.torque && la.speed == lb.speed &&
                          la.position_lower == lb.position_lower &&
                          la.position_upper == lb.position_upper;
  bool same_waypoints = a.waypoints.size() == b.waypoints.size();
  for (std::size_t i = 0; same_waypoints && i < a.waypoints.size(); ++i)
    same_waypoints = a.waypoints[i].id == b.waypoints[i].id && a.waypoints[i].p == b.waypoints[i].p;
  return a.name == b.name && same_robot && a.start == b.start && a.goal == b.goal &&
         a.elbow == b.elbow && a.t_final == b.t_final && same_waypoints &&
         a.reference_orders == b.reference_orders;
}

std::string write_temp_file(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// --- the shipped paper instances -------------------------------------------------------

struct Shipped {
  const char* name;
  std::size_t waypoints;
  double t_final;
};

TEST(ShippedInstances, LoadWithExpectedShapeAndPermutationOrders) {
  const Shipped shipped[] = {{"LIN-12A", 12, 4}, {"LIN-12B", 12, 4}, {"LIN-18A", 18, 6},
                             {"LIN-18B", 18, 6}, {"LIN-18C", 18, 6}, {"LAT-12", 12, 4},
                             {"LAT-18", 18, 6}};
  for (const auto& s : shipped) {
    SCOPED_TRACE(s.name);
    const Instance instance = load_instance(kInstancesDir + "/" + s.name + ".json");
    EXPECT_EQ(instance.name, s.name);
    EXPECT_EQ(instance.waypoints.size(), s.waypoints);
    EXPECT_EQ(instance.t_final, s.t_final);
    EXPECT_EQ(instance.elbow, Elbow::Down);
    for (std::size_t i = 0; i < instance.waypoints.size(); ++i)
      EXPECT_EQ(instance.waypoints[i].id, static_cast<int>(i) + 1);
    ASSERT_EQ(instance.reference_orders.count("paper-multistart"), 1u);
    ASSERT_EQ(instance.reference_orders.count("paper-bonmin"), 1u);
    for (const auto& [order_name, order] : instance.reference_orders) {
      EXPECT_NO_THROW(check_visit_order(instance, order)) << order_name;
    }
  }
}

TEST(ShippedInstances, SpotCheckCoordinatesFromThePaper) {
  const Instance lin = load_instance(kInstancesDir + "/LIN-18B.json");
  EXPECT_EQ(lin.start, (Vec2{0.2664, 0.7353}));
  EXPECT_EQ(lin.goal, (Vec2{0.933149, 0.232556}));
  EXPECT_EQ(lin.waypoints[7].p, (Vec2{0.450359, 0.571340}));   // p8
  EXPECT_EQ(lin.waypoints[17].p, (Vec2{0.854711, 0.291699}));  // p18
  const Instance lat = load_instance(kInstancesDir + "/LAT-12.json");
  EXPECT_EQ(lat.waypoints[2].p, (Vec2{-0.0403301, 0.439792}));  // p3
  EXPECT_EQ(lat.reference_orders.at("paper-bonmin"),
            (std::vector<int>{1, 2, 7, 3, 4, 5, 6, 12, 11, 10, 9, 8}));
}

// --- valid input -----------------------------------------------------------------------

TEST(InstanceFromJson, ReadsAValidInstanceWithDefaults) {
  json j = valid_instance();
  j.erase("name");
  // Keys the repository's files carry and the reader ignores.
  j["source"] = "a test";
  j["description"] = "three waypoints";
  j["generator"] = {{"family", "random"}, {"seed", 1}};
  const Instance instance = instance_from_json(j);
  EXPECT_EQ(instance.name, "unnamed");
  EXPECT_EQ(instance.elbow, Elbow::Down);
  EXPECT_EQ(instance.robot.l1, 1.0);
  EXPECT_EQ(instance.robot.I2, 1.0 / 12.0);
  EXPECT_EQ(instance.robot.gravity, 0.0);
  EXPECT_FALSE(instance.robot.friction.any());
  EXPECT_EQ(instance.robot.friction.coulomb_smoothing, 0.01);
  EXPECT_FALSE(instance.robot.limits.any());
  EXPECT_EQ(instance.waypoints.size(), 3u);
  EXPECT_EQ(instance.waypoints[1].p, (Vec2{0.472266, 0.616427}));
  EXPECT_EQ(instance.index_of(3), 2);
  EXPECT_EQ(instance.index_of(42), -1);
}

TEST(InstanceFromJson, ReadsRobotOverridesAndElbowUp) {
  json j = valid_instance();
  j["robot"] = {{"l1", 1.2}, {"r2", 0.3}};
  j["elbow"] = "up";
  const Instance instance = instance_from_json(j);
  EXPECT_EQ(instance.robot.l1, 1.2);
  EXPECT_EQ(instance.robot.r2, 0.3);
  EXPECT_EQ(instance.robot.l2, 1.0);
  EXPECT_EQ(instance.elbow, Elbow::Up);
}

TEST(InstanceFromJson, ReadsGravityFrictionAndLimits) {
  json j = valid_instance();
  j["robot"] = {{"gravity", 9.81},
                {"friction", {{"viscous", {0.1, 0.2}}, {"coulomb", {0.3, 0.4}}, {"coulomb_smoothing", 0.05}}},
                {"limits",
                 {{"torque", {20, 10}}, {"speed", {3, 4}}, {"position", {{-1.5, 2.5}, {-3, 3}}}}}};
  const Instance instance = instance_from_json(j);
  const RobotParams& r = instance.robot;
  EXPECT_EQ(r.gravity, 9.81);
  EXPECT_EQ(r.friction.viscous, (Vec2{0.1, 0.2}));
  EXPECT_EQ(r.friction.coulomb, (Vec2{0.3, 0.4}));
  EXPECT_EQ(r.friction.coulomb_smoothing, 0.05);
  EXPECT_EQ(r.limits.torque, (Vec2{20, 10}));
  EXPECT_EQ(r.limits.speed, (Vec2{3, 4}));
  EXPECT_EQ(r.limits.position_lower, (Vec2{-1.5, -3}));
  EXPECT_EQ(r.limits.position_upper, (Vec2{2.5, 3}));
  EXPECT_EQ(r.l1, 1.0);  // the other keys keep their defaults
}

TEST(InstanceFromJson, ReadsAnySubsetOfLimitsAndFriction) {
  json j = valid_instance();
  j["robot"] = {{"limits", {{"speed", {3, 4}}}}, {"friction", {{"coulomb", {0.3, 0.4}}}}};
  Instance instance = instance_from_json(j);
  EXPECT_EQ(instance.robot.limits.speed, (Vec2{3, 4}));
  EXPECT_FALSE(instance.robot.limits.has_torque());
  EXPECT_FALSE(instance.robot.limits.has_position());
  EXPECT_EQ(instance.robot.friction.viscous, (Vec2{0, 0}));
  EXPECT_EQ(instance.robot.friction.coulomb, (Vec2{0.3, 0.4}));
  EXPECT_EQ(instance.robot.friction.coulomb_smoothing, 0.01);

  j["robot"] = {{"limits", json::object()}, {"friction", {{"coulomb_smoothing", 0.2}}}};
  instance = instance_from_json(j);
  EXPECT_FALSE(instance.robot.limits.any());
  EXPECT_FALSE(instance.robot.friction.any());
  EXPECT_EQ(instance.robot.friction.coulomb_smoothing, 0.2);
}

TEST(InstanceFromJson, StartEqualToGoalIsAllowed) {
  json j = valid_instance();
  j["goal"] = j["start"];
  EXPECT_NO_THROW(instance_from_json(j));
}

TEST(LoadInstance, NameDefaultsToFileStem) {
  json j = valid_instance();
  j.erase("name");
  const std::string path = write_temp_file("stem_test.json", j.dump());
  EXPECT_EQ(load_instance(path).name, "stem_test");
  std::remove(path.c_str());
}

// --- bad input -------------------------------------------------------------------------

struct BadCase {
  const char* what;
  std::function<void(json&)> break_it;
  std::vector<std::string> expected;  // substrings the message must contain
};

TEST(InstanceFromJson, RejectsEveryKindOfBadInputNamingTheField) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadCase> cases = {
      // missing fields and wrong types
      {"not an object", [](json& j) { j = json::array(); }, {"instance", "object"}},
      {"missing start", [](json& j) { j.erase("start"); }, {"start", "missing"}},
      {"missing goal", [](json& j) { j.erase("goal"); }, {"goal", "missing"}},
      {"missing t_final", [](json& j) { j.erase("t_final"); }, {"t_final", "missing"}},
      {"missing waypoints", [](json& j) { j.erase("waypoints"); }, {"waypoints", "missing"}},
      {"missing waypoint id", [](json& j) { j["waypoints"][0].erase("id"); }, {"waypoints[0].id"}},
      {"missing waypoint y", [](json& j) { j["waypoints"][2].erase("y"); }, {"waypoints[2].y"}},
      {"x is a string",
       [](json& j) { j["waypoints"][1]["x"] = "abc"; },
       {"waypoints[1].x", "expected a number", "\"abc\""}},
      {"start is a string", [](json& j) { j["start"] = "here"; }, {"start", "\"here\""}},
      {"start has one number", [](json& j) { j["start"] = {1.0}; }, {"start", "[1.0]"}},
      {"goal entry is null", [](json& j) { j["goal"][1] = nullptr; }, {"goal[1]", "null"}},
      {"t_final is a string", [](json& j) { j["t_final"] = "4"; }, {"t_final", "\"4\""}},
      {"t_final is a bool", [](json& j) { j["t_final"] = true; }, {"t_final", "true"}},
      {"waypoints is an object", [](json& j) { j["waypoints"] = json::object(); }, {"waypoints"}},
      {"waypoint is a number", [](json& j) { j["waypoints"][1] = 5; }, {"waypoints[1]"}},
      {"id is fractional",
       [](json& j) { j["waypoints"][1]["id"] = 1.5; },
       {"waypoints[1].id", "integer", "1.5"}},
      {"id is a string", [](json& j) { j["waypoints"][1]["id"] = "2"; }, {"waypoints[1].id"}},
      {"id overflows int",
       [](json& j) { j["waypoints"][1]["id"] = 1LL << 40; },
       {"waypoints[1].id", "range"}},
      {"name is a number", [](json& j) { j["name"] = 5; }, {"name"}},
      {"name is empty", [](json& j) { j["name"] = ""; }, {"name", "empty"}},
      {"robot is an array", [](json& j) { j["robot"] = json::array(); }, {"robot"}},
      {"robot value is a string",
       [](json& j) {
         j["robot"] = {{"m1", "heavy"}};
       },
       {"robot.m1", "\"heavy\""}},
      {"unknown robot key",
       [](json& j) {
         j["robot"] = {{"L1", 1.0}};
       },
       {"robot.L1", "unknown"}},
      // non-finite numbers
      {"t_final inf", [inf](json& j) { j["t_final"] = inf; }, {"t_final", "finite", "inf"}},
      {"waypoint y -inf",
       [inf](json& j) { j["waypoints"][0]["y"] = -inf; },
       {"waypoints[0].y", "finite"}},
      {"start x inf", [inf](json& j) { j["start"][0] = inf; }, {"start[0]", "finite"}},
      {"robot l1 inf",
       [inf](json& j) {
         j["robot"] = {{"l1", inf}};
       },
       {"robot.l1", "finite"}},
      // reach
      {"start out of reach",
       [](json& j) {
         j["start"] = {2.5, 0.1};
       },
       {"start at (2.5, 0.1) is out of reach", "not in [0, 2]"}},
      {"goal out of reach",
       [](json& j) {
         j["goal"] = {0.0, -3.0};
       },
       {"goal", "out of reach"}},
      {"waypoint out of reach",
       [](json& j) { j["waypoints"][2]["x"] = 2.5; },
       {"waypoints[2] (id 3)", "out of reach", "distance 2.55"}},
      {"inside the inner radius",
       [](json& j) {
         j["robot"] = {{"l2", 0.5}, {"r2", 0.25}};
         j["waypoints"][0]["x"] = 0.1;
         j["waypoints"][0]["y"] = 0.1;
       },
       {"waypoints[0] (id 1)", "out of reach", "[0.5, 1.5]"}},
      // identity and coincidence
      {"duplicate id",
       [](json& j) { j["waypoints"][2]["id"] = 1; },
       {"waypoints[2]", "duplicate waypoint id 1"}},
      {"coincident waypoints",
       [](json& j) {
         j["waypoints"][2]["x"] = 0.455718;
         j["waypoints"][2]["y"] = 0.660622 + 1e-10;
       },
       {"waypoints[2] (id 3)", "coincides with waypoints[0] (id 1)"}},
      {"waypoint at the start",
       [](json& j) {
         j["waypoints"][1]["x"] = 1.0843;
         j["waypoints"][1]["y"] = 0.459365;
       },
       {"waypoints[1] (id 2)", "coincides with start"}},
      {"waypoint at the goal",
       [](json& j) {
         j["waypoints"][1]["x"] = 0.637747;
         j["waypoints"][1]["y"] = 0.174476;
       },
       {"waypoints[1] (id 2)", "coincides with goal"}},
      // values out of range
      {"t_final zero", [](json& j) { j["t_final"] = 0; }, {"t_final", "must be > 0", "got 0"}},
      {"t_final negative", [](json& j) { j["t_final"] = -1; }, {"t_final: must be > 0, got -1"}},
      {"no waypoints", [](json& j) { j["waypoints"] = json::array(); }, {"waypoints", "empty"}},
      {"zero length",
       [](json& j) {
         j["robot"] = {{"l1", 0.0}};
       },
       {"robot.l1", "> 0"}},
      {"negative mass",
       [](json& j) {
         j["robot"] = {{"m2", -1.0}};
       },
       {"robot.m2", "> 0", "-1"}},
      {"zero inertia",
       [](json& j) {
         j["robot"] = {{"I1", 0.0}};
       },
       {"robot.I1", "> 0"}},
      {"zero r1",
       [](json& j) {
         j["robot"] = {{"r1", 0.0}};
       },
       {"robot.r1", "> 0"}},
      {"r2 beyond l2",
       [](json& j) {
         j["robot"] = {{"r2", 1.5}};
       },
       {"robot.r2", "(0, l2]", "1.5"}},
      {"unknown elbow", [](json& j) { j["elbow"] = "sideways"; }, {"elbow", "\"sideways\""}},
      {"elbow not a string", [](json& j) { j["elbow"] = 1; }, {"elbow"}},
      // unknown keys, with the nearest known key suggested
      {"robot key with a typo",
       [](json& j) {
         j["robot"] = {{"gravty", 9.81}};
       },
       {"robot.gravty: unknown key (did you mean \"gravity\"?)"}},
      {"unknown robot key far from any",
       [](json& j) {
         j["robot"] = {{"mass", 1.0}};
       },
       {"robot.mass: unknown key", "l1, l2, m1, m2, r1, r2, I1, I2, gravity, friction, limits"}},
      {"limits key with a typo",
       [](json& j) {
         j["robot"] = {{"limits", {{"torqe", {1, 1}}}}};
       },
       {"robot.limits.torqe: unknown key (did you mean \"torque\"?)"}},
      {"unknown limits key",
       [](json& j) {
         j["robot"] = {{"limits", {{"acceleration", {1, 1}}}}};
       },
       {"robot.limits.acceleration: unknown key", "torque, speed, position"}},
      {"friction key with a typo",
       [](json& j) {
         j["robot"] = {{"friction", {{"viscus", {1, 1}}}}};
       },
       {"robot.friction.viscus: unknown key (did you mean \"viscous\"?)"}},
      {"friction smoothing key with a typo",
       [](json& j) {
         j["robot"] = {{"friction", {{"coulomb_smoothin", 0.1}}}};
       },
       {"robot.friction.coulomb_smoothin", "did you mean \"coulomb_smoothing\"?"}},
      {"unknown friction key",
       [](json& j) {
         j["robot"] = {{"friction", {{"stiction", {1, 1}}}}};
       },
       {"robot.friction.stiction: unknown key", "viscous, coulomb, coulomb_smoothing"}},
      {"top-level key with a typo",
       [](json& j) { j["elbw"] = "up"; },
       {"elbw: unknown key (did you mean \"elbow\"?)"}},
      {"unknown top-level key",
       [](json& j) { j["comment"] = "no longer ignored"; },
       {"comment: unknown key", "expected name, source, description, robot"}},
      {"waypoint key with a typo",
       [](json& j) { j["waypoints"][1]["idd"] = 2; },
       {"waypoints[1].idd: unknown key (did you mean \"id\"?)"}},
      {"unknown waypoint key",
       [](json& j) { j["waypoints"][2]["label"] = "p3"; },
       {"waypoints[2].label: unknown key (expected id, x, y)"}},
      // gravity and friction
      {"negative gravity",
       [](json& j) {
         j["robot"] = {{"gravity", -9.81}};
       },
       {"robot.gravity: must be >= 0", "-9.81"}},
      {"gravity is a string",
       [](json& j) {
         j["robot"] = {{"gravity", "down"}};
       },
       {"robot.gravity", "expected a number", "\"down\""}},
      {"gravity inf",
       [inf](json& j) {
         j["robot"] = {{"gravity", inf}};
       },
       {"robot.gravity", "finite"}},
      {"friction is an array",
       [](json& j) {
         j["robot"] = {{"friction", json::array({0.1, 0.2})}};
       },
       {"robot.friction", "expected an object"}},
      {"negative viscous friction",
       [](json& j) {
         j["robot"] = {{"friction", {{"viscous", {0.1, -0.2}}}}};
       },
       {"robot.friction.viscous[1]: must be >= 0, got -0.2"}},
      {"negative coulomb friction",
       [](json& j) {
         j["robot"] = {{"friction", {{"coulomb", {-0.3, 0.4}}}}};
       },
       {"robot.friction.coulomb[0]: must be >= 0, got -0.3"}},
      {"viscous friction is one number",
       [](json& j) {
         j["robot"] = {{"friction", {{"viscous", 0.1}}}};
       },
       {"robot.friction.viscous", "expected an array [b1, b2]", "0.1"}},
      {"zero coulomb smoothing",
       [](json& j) {
         j["robot"] = {{"friction", {{"coulomb_smoothing", 0}}}};
       },
       {"robot.friction.coulomb_smoothing: must be > 0, got 0"}},
      {"negative coulomb smoothing",
       [](json& j) {
         j["robot"] = {{"friction", {{"coulomb_smoothing", -0.01}}}};
       },
       {"robot.friction.coulomb_smoothing: must be > 0", "-0.01"}},
      // limits
      {"limits is a number",
       [](json& j) {
         j["robot"] = {{"limits", 5}};
       },
       {"robot.limits", "expected an object"}},
      {"negative torque limit",
       [](json& j) {
         j["robot"] = {{"limits", {{"torque", {5, -1}}}}};
       },
       {"robot.limits.torque[1]: must be > 0, got -1"}},
      {"zero speed limit",
       [](json& j) {
         j["robot"] = {{"limits", {{"speed", {0, 2}}}}};
       },
       {"robot.limits.speed[0]: must be > 0, got 0"}},
      {"infinite torque limit",
       [inf](json& j) {
         j["robot"] = {{"limits", {{"torque", {inf, 1}}}}};
       },
       {"robot.limits.torque[0]", "finite"}},
      {"torque limit with three entries",
       [](json& j) {
         j["robot"] = {{"limits", {{"torque", {1, 2, 3}}}}};
       },
       {"robot.limits.torque", "expected an array [t1, t2]", "[1,2,3]"}},
      {"speed limit entry is a string",
       [](json& j) {
         j["robot"] = {{"limits", {{"speed", {"fast", 2}}}}};
       },
       {"robot.limits.speed[0]", "expected a number", "\"fast\""}},
      {"position lo equal to hi",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{1, 1}, {-3, 3}}}}}};
       },
       {"robot.limits.position[0]", "lo < hi", "[1, 1]"}},
      {"position lo above hi",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{-3, 3}, {2, -2}}}}}};
       },
       {"robot.limits.position[1]", "lo < hi", "[2, -2]"}},
      {"position is one pair",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {-1, 1}}}}};
       },
       {"robot.limits.position[0]", "expected an array [lo, hi]"}},
      {"position has one joint",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", json::array({json::array({-1, 1})})}}}};
       },
       {"robot.limits.position", "expected an array [[lo1, hi1], [lo2, hi2]]"}},
      {"position range with three numbers",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{-1, 0, 1}, {-3, 3}}}}}};
       },
       {"robot.limits.position[0]", "[-1,0,1]"}},
      {"position bound is null",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{-1, 1}, {-3, nullptr}}}}}};
       },
       {"robot.limits.position[1][1]", "null"}},
      // reach within the position limits
      {"waypoint out of reach within the position limits",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{-1, 2.5}, {-3, 3}}}}}};
         j["waypoints"][2]["x"] = -0.5;
         j["waypoints"][2]["y"] = -0.6;
       },
       {"waypoints[2] (id 3) at (-0.5, -0.6): no configuration within robot.limits.position",
        "q1 in [-1, 2.5], q2 in [-3, 3]"}},
      {"goal out of reach within the position limits",
       [](json& j) {
         // The goal's q1 is -0.967 (down) or 1.501 (up); the start's -0.541 or 1.342.
         j["robot"] = {{"limits", {{"position", {{-0.9, 1.45}, {-3, 3}}}}}};
       },
       {"goal at (0.637747, 0.174476): no configuration within robot.limits.position"}},
      {"start only on the other branch",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{-3, 3}, {-3, 0}}}}}};
       },
       {"start: no configuration on the \"down\" branch within robot.limits.position (the "
        "\"up\" branch fits; set \"elbow\": \"up\")",
        "(1.0843, 0.459365)"}},
      {"start on neither branch",
       [](json& j) {
         j["robot"] = {{"limits", {{"position", {{3, 3.1}, {-3, 3}}}}}};
       },
       {"start", "no configuration within robot.limits.position on either elbow branch",
        "(1.0843, 0.459365)"}},
      // reference orders
      {"orders not an object",
       [](json& j) { j["reference_orders"] = json::array(); },
       {"reference_orders"}},
      {"order not an array",
       [](json& j) { j["reference_orders"]["mine"] = 3; },
       {"reference_orders.mine"}},
      {"order too short",
       [](json& j) {
         j["reference_orders"]["mine"] = {3, 1};
       },
       {"reference_orders.mine", "2 entries", "(3)"}},
      {"order unknown id",
       [](json& j) {
         j["reference_orders"]["mine"] = {3, 1, 9};
       },
       {"reference_orders.mine", "unknown waypoint id 9"}},
      {"order repeats an id",
       [](json& j) {
         j["reference_orders"]["mine"] = {3, 1, 3};
       },
       {"reference_orders.mine", "id 3 repeated"}},
      {"order entry not an integer",
       [](json& j) { j["reference_orders"]["mine"][1] = "x"; },
       {"reference_orders.mine[1]"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    json j = valid_instance();
    c.break_it(j);
    const std::string message = input_error_of([&] { instance_from_json(j); });
    for (const auto& part : c.expected)
      EXPECT_NE(message.find(part), std::string::npos)
          << "message \"" << message << "\" lacks \"" << part << "\"";
  }
}

// --- joint limits: the start's branch and its configuration ----------------------------

TEST(InstanceFromJson, StartMustFitThePositionLimitsOnItsOwnBranch) {
  json j = valid_instance();
  // Only the elbow-up branch (q2 <= 0) fits; the goal and waypoints fit on it.
  j["robot"] = {{"limits", {{"position", {{-3, 3}, {-3, 0}}}}}};
  std::string message = input_error_of([&] { instance_from_json(j); });
  EXPECT_EQ(message.rfind("start: no configuration on the \"down\" branch", 0), 0u) << message;
  j["elbow"] = "up";
  EXPECT_NO_THROW(instance_from_json(j));

  // Only the elbow-down branch fits: the start's up configuration has q1 = 1.342.
  j["robot"] = {{"limits", {{"position", {{-1.2, 1.2}, {-3, 3}}}}}};
  message = input_error_of([&] { instance_from_json(j); });
  EXPECT_NE(message.find("start: no configuration on the \"up\" branch within robot.limits.position "
                         "(the \"down\" branch fits; set \"elbow\": \"down\")"),
            std::string::npos)
      << message;
  j["elbow"] = "down";
  EXPECT_NO_THROW(instance_from_json(j));
}

TEST(InstanceFromJson, GoalAndWaypointsMayUseEitherBranch) {
  json j = valid_instance();
  // q1 in [-0.6, 2.2]: the start fits elbow-down (q1 = -0.541), the instance's branch;
  // the goal only elbow-up (q1 = -0.967 down, 1.501 up), which is enough for a goal.
  j["robot"] = {{"limits", {{"position", {{-0.6, 2.2}, {-3, 3}}}}}};
  const Instance instance = instance_from_json(j);
  EXPECT_EQ(instance.elbow, Elbow::Down);
  EXPECT_TRUE(instance.robot.limits.has_position());
}

TEST(StartConfiguration, WithoutPositionLimitsIsTheInverseKinematics) {
  for (const char* elbow : {"down", "up"}) {
    SCOPED_TRACE(elbow);
    json j = valid_instance();
    j["elbow"] = elbow;
    j["robot"] = {{"limits", {{"torque", {5, 5}}, {"speed", {2, 2}}}}};
    const Instance instance = instance_from_json(j);
    const Vec2 expected =
        RobotModel(instance.robot).inverse_kinematics(instance.start, instance.elbow).value();
    EXPECT_EQ(start_configuration(instance), expected);
  }
}

TEST(StartConfiguration, ShiftsByAWholeTurnIntoThePositionRange) {
  json j = valid_instance();
  // The elbow-down start is q = (-0.541, 1.883); q1 in [4, 7] holds only q1 + 2 pi.
  j["robot"] = {{"limits", {{"position", {{4, 7}, {-3.2, 3.2}}}}}};
  const Instance instance = instance_from_json(j);
  const Vec2 ik = RobotModel(instance.robot).inverse_kinematics(instance.start, Elbow::Down).value();
  const Vec2 q = start_configuration(instance);
  EXPECT_NEAR(q[0], ik[0] + 2.0 * M_PI, 1e-12);
  EXPECT_EQ(q[1], ik[1]);
  EXPECT_TRUE(instance.robot.limits.within_position(q));
  const Vec2 p = RobotModel(instance.robot).forward_kinematics(q);
  EXPECT_NEAR(p[0], instance.start[0], 1e-12);
  EXPECT_NEAR(p[1], instance.start[1], 1e-12);

  // Elbow-up, q1 = 1.342 or 1.342 + 2 pi = 7.625: neither lies in [4, 7].
  j["elbow"] = "up";
  const std::string message = input_error_of([&] { instance_from_json(j); });
  EXPECT_NE(message.find("start: no configuration on the \"up\" branch"), std::string::npos)
      << message;
}

TEST(StartConfiguration, OfSeveralInRangeTakesTheOneClosestToTheInverseKinematics) {
  json j = valid_instance();
  // q1 in [-7, 7] holds q1 - 2 pi, q1 and q1 + 2 pi; q2 in [-7, 7] holds q2 - 2 pi and q2.
  j["robot"] = {{"limits", {{"position", {{-7, 7}, {-7, 7}}}}}};
  Instance instance = instance_from_json(j);
  EXPECT_EQ(start_configuration(instance),
            RobotModel(instance.robot).inverse_kinematics(instance.start, Elbow::Down).value());
  // q2 in [3, 9] holds only q2 + 2 pi = 8.166; q1 in [-7, 7] still has three.
  j["robot"] = {{"limits", {{"position", {{-7, 7}, {3, 9}}}}}};
  instance = instance_from_json(j);
  const Vec2 ik = RobotModel(instance.robot).inverse_kinematics(instance.start, Elbow::Down).value();
  const Vec2 q = start_configuration(instance);
  EXPECT_EQ(q[0], ik[0]);
  EXPECT_NEAR(q[1], ik[1] + 2.0 * M_PI, 1e-12);
}

TEST(LoadInstance, FileErrorsNameThePath) {
  const std::string missing = testing::TempDir() + "no_such_instance.json";
  std::string message = input_error_of([&] { load_instance(missing); });
  EXPECT_NE(message.find(missing), std::string::npos) << message;

  message = input_error_of([&] { load_instance(testing::TempDir()); });
  EXPECT_NE(message.find("directory"), std::string::npos) << message;

  const std::string text = valid_instance().dump();
  const std::string bad_files[][2] = {
      {"truncated.json", text.substr(0, text.size() / 2)},
      {"invalid.json", "{\"start\": [1, 2],, }"},
      {"empty.json", ""},
      {"overflow.json", "{\"t_final\": 1e999}"},
  };
  for (const auto& [name, contents] : bad_files) {
    SCOPED_TRACE(name);
    const std::string path = write_temp_file(name, contents);
    message = input_error_of([&] { load_instance(path); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("JSON"), std::string::npos) << message;
    std::remove(path.c_str());
  }

  // A validation error from a file names the path and the field.
  json j = valid_instance();
  j["t_final"] = -1;
  const std::string path = write_temp_file("negative_time.json", j.dump());
  message = input_error_of([&] { load_instance(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("t_final"), std::string::npos) << message;
  std::remove(path.c_str());
}

// --- round trip ------------------------------------------------------------------------

TEST(InstanceToJson, RoundTripsExactly) {
  json j = valid_instance();
  j["robot"] = {{"l1", 1.3},
                {"l2", 0.7},
                {"m1", 2.5},
                {"m2", 0.1},
                {"r1", 0.65},
                {"r2", 1.0 / 3.0},
                {"I1", 0.123456789012345},
                {"I2", 1e-3}};
  j["elbow"] = "up";
  j["waypoints"][0]["x"] = 0.1 + 0.2;  // not exactly representable in few digits
  const Instance original = instance_from_json(j);

  const json written = instance_to_json(original);
  EXPECT_EQ(written["robot"].size(), 8u);
  EXPECT_EQ(written["elbow"], "up");
  EXPECT_TRUE(same_instance(instance_from_json(written), original));
  // Through text, as files are stored.
  EXPECT_TRUE(same_instance(instance_from_json(json::parse(written.dump())), original));

  Instance without_orders = original;
  without_orders.reference_orders.clear();
  EXPECT_FALSE(instance_to_json(without_orders).contains("reference_orders"));
  EXPECT_TRUE(same_instance(instance_from_json(instance_to_json(without_orders)), without_orders));
}

TEST(InstanceToJson, RoundTripsGravityFrictionAndLimits) {
  json j = valid_instance();
  j["robot"] = {{"gravity", 9.81},
                {"friction", {{"viscous", {0.1, 0.2}}, {"coulomb", {0.3, 0.4}}, {"coulomb_smoothing", 0.05}}},
                {"limits",
                 {{"torque", {20, 10}}, {"speed", {3, 4}}, {"position", {{-1.5, 2.5}, {-3, 1.0 / 3.0}}}}}};
  j["elbow"] = "up";
  const Instance original = instance_from_json(j);
  const json written = instance_to_json(original);
  EXPECT_EQ(written["robot"]["gravity"], 9.81);
  EXPECT_EQ(written["robot"]["friction"], j["robot"]["friction"]);
  EXPECT_EQ(written["robot"]["limits"], j["robot"]["limits"]);
  EXPECT_TRUE(same_instance(instance_from_json(json::parse(written.dump())), original));
}

TEST(InstanceToJson, WritesOnlyTheOptionalKeysThatArePresent) {
  struct Case {
    const char* what;
    json robot;     // as read
    json expected;  // the optional part of the robot as written
  };
  const std::vector<Case> cases = {
      {"none", json::object(), json::object()},
      {"gravity only", {{"gravity", 1.62}}, {{"gravity", 1.62}}},
      {"zero gravity", {{"gravity", 0}}, json::object()},
      {"speed limit only", {{"limits", {{"speed", {3, 4}}}}}, {{"limits", {{"speed", {3, 4}}}}}},
      {"position limit only",
       {{"limits", {{"position", {{-3, 3}, {-3, 3}}}}}},
       {{"limits", {{"position", {{-3, 3}, {-3, 3}}}}}}},
      {"empty limits", {{"limits", json::object()}}, json::object()},
      {"viscous friction only",
       {{"friction", {{"viscous", {0.1, 0}}}}},
       {{"friction", {{"viscous", {0.1, 0}}}}}},
      {"coulomb friction writes its smoothing",
       {{"friction", {{"coulomb", {0, 0.4}}}}},
       {{"friction", {{"coulomb", {0, 0.4}}, {"coulomb_smoothing", 0.01}}}}},
      {"smoothing given", {{"friction", {{"coulomb_smoothing", 0.2}}}},
       {{"friction", {{"coulomb_smoothing", 0.2}}}}},
      {"zero friction", {{"friction", {{"viscous", {0, 0}}, {"coulomb", {0, 0}}}}}, json::object()},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    json j = valid_instance();
    j["robot"] = c.robot;
    const Instance original = instance_from_json(j);
    json written = instance_to_json(original)["robot"];
    for (const char* key : {"l1", "l2", "m1", "m2", "r1", "r2", "I1", "I2"}) {
      EXPECT_TRUE(written.contains(key)) << key;
      written.erase(key);
    }
    EXPECT_EQ(written, c.expected);
    EXPECT_TRUE(same_instance(instance_from_json(json::parse(instance_to_json(original).dump())),
                              original));
  }
}

TEST(InstanceToJson, RoundTripsEveryShippedInstance) {
  for (const char* name :
       {"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12", "LAT-18"}) {
    SCOPED_TRACE(name);
    const std::string path = kInstancesDir + "/" + name + ".json";
    const Instance instance = load_instance(path);
    const json written = instance_to_json(instance);
    EXPECT_TRUE(same_instance(instance_from_json(json::parse(written.dump())), instance));
    // The robot is written exactly as the file has it: no new keys appear.
    std::ifstream in(path);
    EXPECT_EQ(written["robot"], json::parse(in)["robot"]);
  }
}

// Every instance file of the repository loads: the shipped ones, the test fixtures and
// the instances embedded in result fixtures. (Suites and files that are not instances,
// or not JSON, are skipped.)
TEST(LoadInstance, EveryInstanceFileOfTheRepositoryLoads) {
  namespace fs = std::filesystem;
  int loaded = 0;
  for (const std::string& root : {kInstancesDir, std::string(MULTIGOAL_TESTS_DIR)}) {
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      if (entry.path().extension() != ".json") continue;
      if (entry.path().parent_path().filename() == "suites") continue;
      // Fuzzing inputs are bad on purpose (FuzzRegressions, below).
      if (entry.path().string().find("/fuzz/") != std::string::npos) continue;
      SCOPED_TRACE(entry.path().string());
      std::ifstream in(entry.path());
      const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (!j.is_object()) continue;
      if (j.contains("start")) {
        EXPECT_NO_THROW(load_instance(entry.path().string()));
        ++loaded;
      } else if (j.contains("instance") && j["instance"].is_object()) {
        EXPECT_NO_THROW(instance_from_json(j["instance"]));
        ++loaded;
      }
    }
  }
  EXPECT_GE(loaded, 12);  // 7 shipped, 2 accuracy fixtures, 3 report fixtures
}

// --- visit orders ----------------------------------------------------------------------

TEST(CheckVisitOrder, AcceptsPermutationsOnly) {
  const Instance instance = instance_from_json(valid_instance());
  EXPECT_NO_THROW(check_visit_order(instance, {1, 2, 3}));
  EXPECT_NO_THROW(check_visit_order(instance, {3, 1, 2}));

  std::string message = input_error_of([&] { check_visit_order(instance, {1, 2}); });
  EXPECT_NE(message.find("2 entries"), std::string::npos) << message;
  message = input_error_of([&] { check_visit_order(instance, {1, 2, 3, 1}); });
  EXPECT_NE(message.find("4 entries"), std::string::npos) << message;
  message = input_error_of([&] { check_visit_order(instance, {}); });
  EXPECT_NE(message.find("0 entries"), std::string::npos) << message;
  message = input_error_of([&] { check_visit_order(instance, {1, 7, 3}); });
  EXPECT_NE(message.find("unknown waypoint id 7"), std::string::npos) << message;
  EXPECT_NE(message.find("[1]"), std::string::npos) << message;
  message = input_error_of([&] { check_visit_order(instance, {2, 1, 2}); });
  EXPECT_NE(message.find("id 2 repeated"), std::string::npos) << message;
}

// Inputs the fuzzers found that once crashed a reader or ran out of memory: each is now
// an InputError naming a field, like any other bad input.
TEST(FuzzRegressions, EveryFoundInputIsAnInputError) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(MULTIGOAL_TESTS_DIR) / "fuzz" / "regressions";
  int checked = 0;
  for (const char* reader : {"instance", "result"}) {
    if (!fs::is_directory(root / reader)) continue;
    for (const auto& entry : fs::directory_iterator(root / reader)) {
      SCOPED_TRACE(entry.path().string());
      std::ifstream in(entry.path());
      const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
      ASSERT_FALSE(j.is_discarded());
      try {
        if (std::string(reader) == "instance")
          (void)instance_from_json(j);
        else
          (void)result_from_json(j);
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) {
        // The message goes into JSON reports: it must be valid UTF-8.
        EXPECT_NO_THROW(json(e.what()).dump()) << e.what();
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace multigoal
