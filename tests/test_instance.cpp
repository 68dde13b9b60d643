#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "instance.hpp"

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
  const bool same_robot = ra.l1 == rb.l1 && ra.l2 == rb.l2 && ra.m1 == rb.m1 && ra.m2 == rb.m2 &&
                          ra.r1 == rb.r1 && ra.r2 == rb.r2 && ra.I1 == rb.I1 && ra.I2 == rb.I2;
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
  j["comment"] = "unknown top-level keys are ignored";
  const Instance instance = instance_from_json(j);
  EXPECT_EQ(instance.name, "unnamed");
  EXPECT_EQ(instance.elbow, Elbow::Down);
  EXPECT_EQ(instance.robot.l1, 1.0);
  EXPECT_EQ(instance.robot.I2, 1.0 / 12.0);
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

TEST(InstanceToJson, RoundTripsEveryShippedInstance) {
  for (const char* name :
       {"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12", "LAT-18"}) {
    SCOPED_TRACE(name);
    const Instance instance = load_instance(kInstancesDir + "/" + name + ".json");
    EXPECT_TRUE(same_instance(instance_from_json(json::parse(instance_to_json(instance).dump())),
                              instance));
  }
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

}  // namespace
}  // namespace multigoal
