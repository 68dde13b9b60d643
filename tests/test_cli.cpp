// The command line as a user meets it: the built `multigoal` binary is run on instance
// files written to a temporary directory; exit codes, messages and the result file are
// checked. Exit codes (src/cli/commands.hpp): 0 solved / check passed, 2 bad input,
// 3 no solution / check failed.

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using multigoal::test_support::quote;

namespace fs = std::filesystem;
using nlohmann::json;

using Outcome = multigoal::test_support::CommandRun;
using multigoal::test_support::read_text;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}


class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = (fs::temp_directory_path() / "multigoal-cli-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  static fs::path path(const std::string& name) { return dir_ / name; }

  // Runs `multigoal ARGS` (ARGS already quoted where needed), capturing both streams.
  static Outcome run(const std::string& args) { return multigoal::test_support::run_multigoal(dir_, args); }

  // A small valid instance: three waypoints, default robot.
  static json good_instance() {
    return json::parse(R"({
      "name": "cli-small",
      "start": [1.0843, 0.459365],
      "goal": [0.637747, 0.174476],
      "t_final": 2.0,
      "waypoints": [
        {"id": 1, "x": 0.3, "y": 1.1},
        {"id": 2, "x": -0.4, "y": 0.9},
        {"id": 3, "x": 0.2, "y": 0.7}
      ],
      "reference_orders": {"mine": [3, 1, 2]}
    })");
  }

  static std::string write_instance(const std::string& name, const json& j) {
    const fs::path p = path(name);
    write_text(p, j.dump(2));
    return p.string();
  }

  static fs::path dir_;
};

fs::path Cli::dir_;

// ---------------------------------------------------------------------------------------

TEST_F(Cli, SolveWritesTheResultContractAndVerifyAcceptsItButNotATamperedCopy) {
  const std::string instance = write_instance("good.json", good_instance());
  const std::string out = path("good-result.json").string();
  const Outcome r = run("solve " + quote(instance) + " --order 1,2,3 --out " + quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("status:"), std::string::npos) << r.out;

  json j;
  ASSERT_NO_THROW(j = json::parse(read_text(out)));
  for (const char* key : {"instance", "method", "status", "order", "energy", "passage_times", "wall_time_s",
                          "nlp_solves", "solver", "trajectory"})
    EXPECT_TRUE(j.contains(key)) << "missing " << key;
  EXPECT_TRUE(j["instance"].is_object());
  EXPECT_EQ(j["instance"]["name"], "cli-small");
  EXPECT_EQ(j["method"], "fixed-order");
  EXPECT_TRUE(j["status"] == "optimal" || j["status"] == "acceptable") << j["status"];
  EXPECT_EQ(j["order"], json::array({1, 2, 3}));
  ASSERT_TRUE(j["energy"].is_number());
  EXPECT_GT(j["energy"].get<double>(), 0.0);
  ASSERT_TRUE(j["passage_times"].is_array());
  ASSERT_EQ(j["passage_times"].size(), 3u);
  double previous = 0.0;
  for (const auto& t : j["passage_times"]) {
    EXPECT_GT(t.get<double>(), previous);
    previous = t.get<double>();
  }
  EXPECT_LT(previous, 2.0);
  EXPECT_TRUE(j["wall_time_s"].is_number());
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["nlp_solves"].is_number_integer());
  EXPECT_GE(j["nlp_solves"].get<int>(), 1);
  ASSERT_TRUE(j["solver"].is_object());
  ASSERT_TRUE(j["solver"].contains("iterations"));
  EXPECT_TRUE(j["solver"]["iterations"].is_number_integer());
  EXPECT_GT(j["solver"]["iterations"].get<int>(), 0);

  const json& tr = j["trajectory"];
  ASSERT_TRUE(tr.is_object());
  ASSERT_TRUE(tr.contains("t") && tr["t"].is_array());
  const std::size_t n = tr["t"].size();
  EXPECT_GE(n, 2001u);
  for (const char* key : {"t", "q1", "q2", "dq1", "dq2", "tau1", "tau2"}) {
    ASSERT_TRUE(tr.contains(key)) << "trajectory." << key;
    ASSERT_TRUE(tr[key].is_array());
    EXPECT_EQ(tr[key].size(), n) << "trajectory." << key;
  }
  const std::vector<double> t = tr["t"].get<std::vector<double>>();
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_NEAR(t.back(), 2.0, 1e-12);
  const double dt = 2.0 / (n - 1);
  for (std::size_t i = 0; i < n; ++i) ASSERT_NEAR(t[i], i * dt, 1e-12) << "sample " << i << " not uniform";

  const Outcome v = run("verify " + quote(out));
  EXPECT_EQ(v.code, 0) << v.out << v.err;
  EXPECT_NE(v.out.find("PASS"), std::string::npos) << v.out;

  json tampered = j;
  tampered["energy"] = j["energy"].get<double>() * 1.1;
  const std::string bad = path("tampered-result.json").string();
  write_text(bad, tampered.dump());
  const Outcome w = run("verify " + quote(bad));
  EXPECT_EQ(w.code, 3) << w.out << w.err;
  EXPECT_NE(w.err.find("energy"), std::string::npos) << w.err;
}

TEST_F(Cli, ReferenceOrderByName) {
  const std::string instance = write_instance("ref.json", good_instance());
  const std::string out = path("ref-result.json").string();
  const Outcome r = run("solve " + quote(instance) + " --order reference:mine --quiet --out " + quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << "--quiet printed: " << r.out;
  EXPECT_EQ(json::parse(read_text(out))["order"], json::array({3, 1, 2}));
  const Outcome missing = run("solve " + quote(instance) + " --order reference:nope --quiet");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no reference order 'nope'"), std::string::npos) << missing.err;
}

struct BadInstance {
  const char* label;
  std::string text;      // file contents
  const char* message;   // expected in stderr
};

TEST_F(Cli, EveryKindOfBadInstanceExitsTwoNamingTheProblem) {
  const json good = good_instance();
  auto without = [&](const char* key) {
    json j = good;
    j.erase(key);
    return j.dump();
  };
  auto with = [&](const json::json_pointer& at, const json& value) {
    json j = good;
    j[at] = value;
    return j.dump();
  };
  const std::vector<BadInstance> cases = {
      {"missing t_final", without("t_final"), "t_final: missing"},
      {"missing start", without("start"), "start: missing"},
      {"missing waypoints", without("waypoints"), "waypoints: missing"},
      {"t_final a string", with("/t_final"_json_pointer, "2"), "t_final: expected a number"},
      {"start a number", with("/start"_json_pointer, 1.0), "start: expected an array"},
      {"waypoint id a float", with("/waypoints/0/id"_json_pointer, 1.5), "waypoints[0].id: expected an integer"},
      {"unreachable waypoint", with("/waypoints/1/x"_json_pointer, 2.5), "out of reach"},
      {"unreachable goal", with("/goal"_json_pointer, json::array({0.0, 2.1})), "goal at"},
      {"duplicate ids", with("/waypoints/2/id"_json_pointer, 1), "duplicate waypoint id 1"},
      {"coincident waypoints", with("/waypoints/2"_json_pointer, json{{"id", 3}, {"x", 0.3}, {"y", 1.1}}),
       "coincides with waypoints[0]"},
      {"waypoint on the goal", with("/waypoints/2"_json_pointer, json{{"id", 3}, {"x", 0.637747}, {"y", 0.174476}}),
       "coincides with goal"},
      {"t_final zero", with("/t_final"_json_pointer, 0), "t_final: must be > 0"},
      {"t_final negative", with("/t_final"_json_pointer, -1.5), "t_final: must be > 0"},
      {"no waypoints", with("/waypoints"_json_pointer, json::array()), "waypoints: must not be empty"},
      {"zero length", with("/robot"_json_pointer, json{{"l1", 0.0}}), "robot.l1: must be > 0"},
      {"negative mass", with("/robot"_json_pointer, json{{"m2", -1.0}}), "robot.m2: must be > 0"},
      {"zero inertia", with("/robot"_json_pointer, json{{"I1", 0.0}}), "robot.I1: must be > 0"},
      {"truncated JSON", good.dump().substr(0, good.dump().size() / 2), "not valid JSON"},
      {"not an object", "[1, 2, 3]", "expected a JSON object"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    const fs::path p = path("bad" + std::to_string(i) + ".json");
    write_text(p, c.text);
    const Outcome r = run("solve " + quote(p.string()) + " --order 1,2,3 --quiet");
    EXPECT_EQ(r.code, 2) << c.label << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.label << ": stderr was: " << r.err;
    EXPECT_NE(r.err.find(p.filename().string()), std::string::npos) << c.label << ": file not named: " << r.err;
  }
  const std::string absent = path("does-not-exist.json").string();
  const Outcome r = run("solve " + quote(absent) + " --order 1,2,3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot open instance file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does-not-exist.json"), std::string::npos) << r.err;
}

TEST_F(Cli, OrderThatIsNotAPermutationExitsTwo) {
  const std::string instance = write_instance("order.json", good_instance());
  const struct {
    const char* order;
    const char* message;
  } cases[] = {
      {"1,2", "2 entries, expected one per waypoint (3)"},
      {"1,2,3,1", "4 entries"},
      {"1,1,2", "waypoint id 1 repeated"},
      {"1,2,9", "unknown waypoint id 9"},
      {"1,a,2", "'a' is not a waypoint id"},
      {"1,2.5,3", "'2.5' is not a waypoint id"},
      {"1,,3", "'' is not a waypoint id"},
  };
  for (const auto& c : cases) {
    const Outcome r = run("solve " + quote(instance) + " --order " + quote(c.order) + " --quiet");
    EXPECT_EQ(r.code, 2) << c.order << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.order << ": stderr was: " << r.err;
    EXPECT_NE(r.err.find("--order"), std::string::npos) << c.order << ": stderr was: " << r.err;
  }
}

TEST_F(Cli, UsageErrorsAndHelp) {
  const std::string instance = write_instance("usage.json", good_instance());
  const Outcome unknown = run("solve " + quote(instance) + " --order 1,2,3 --bogus");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("--bogus"), std::string::npos) << unknown.err;

  const Outcome no_order = run("solve " + quote(instance));
  EXPECT_EQ(no_order.code, 2);
  EXPECT_NE(no_order.err.find("--order"), std::string::npos) << no_order.err;

  const Outcome no_command = run("");
  EXPECT_EQ(no_command.code, 2);

  const Outcome bad_number = run("solve " + quote(instance) + " --order 1,2,3 --segments many");
  EXPECT_EQ(bad_number.code, 2);
  EXPECT_NE(bad_number.err.find("--segments"), std::string::npos) << bad_number.err;

  const Outcome bad_segments = run("solve " + quote(instance) + " --order 1,2,3 --segments 0");
  EXPECT_EQ(bad_segments.code, 2);
  EXPECT_NE(bad_segments.err.find("segments"), std::string::npos) << bad_segments.err;

  const Outcome help_solve = run("solve --help");
  EXPECT_EQ(help_solve.code, 0) << help_solve.err;
  EXPECT_NE(help_solve.out.find("--order"), std::string::npos) << help_solve.out;
  const Outcome help_verify = run("verify --help");
  EXPECT_EQ(help_verify.code, 0) << help_verify.err;
  EXPECT_NE(help_verify.out.find("--waypoint-tol"), std::string::npos) << help_verify.out;

  const Outcome verify_missing = run("verify " + quote(path("no-such-result.json").string()));
  EXPECT_EQ(verify_missing.code, 2);
  EXPECT_NE(verify_missing.err.find("no-such-result.json"), std::string::npos) << verify_missing.err;

  // An instance file is not a result file.
  const Outcome verify_instance = run("verify " + quote(instance));
  EXPECT_EQ(verify_instance.code, 2);
  EXPECT_NE(verify_instance.err.find("missing field"), std::string::npos) << verify_instance.err;
}

TEST_F(Cli, UnwritableOutputIsRefusedBeforeSolving) {
  // Only timing tells "refused before solving" from "solved, then failed to write" (both
  // exit 2 with the same message and no summary). LAT-18 at 64 segments per phase takes
  // about 16 s to solve on this machine; the refusal took 0.01 s.
  const std::string instance = std::string(MULTIGOAL_INSTANCES_DIR) + "/LAT-18.json";
  const Outcome r = run("solve " + quote(instance) + " --order reference:paper-multistart --segments 64 --out " +
                    quote("/nonexistent-dir/x.json"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/x.json"), std::string::npos) << r.err;
  EXPECT_LT(r.seconds, 1.5) << "took as long as a solve";
  EXPECT_EQ(r.out.find("status:"), std::string::npos) << "a solve summary was printed: " << r.out;
}

TEST_F(Cli, UnsolvedOrderExitsThreeWithoutAResultEnergy) {
  const std::string instance = write_instance("limit.json", good_instance());
  const std::string out = path("limit-result.json").string();
  const Outcome r = run("solve " + quote(instance) + " --order 1,2,3 --time-limit 1e-6 --out " + quote(out));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("time_limit"), std::string::npos) << r.err;
  json j;
  ASSERT_NO_THROW(j = json::parse(read_text(out)));
  EXPECT_EQ(j["status"], "time_limit");
  EXPECT_TRUE(j["energy"].is_null()) << j["energy"];  // NaN is written as null
  EXPECT_TRUE(j["trajectory"]["t"].empty());
  // There is nothing to verify: bad input, not a failed check.
  const Outcome v = run("verify " + quote(out));
  EXPECT_EQ(v.code, 2) << v.err;
  EXPECT_NE(v.err.find("no solution"), std::string::npos) << v.err;
}

}  // namespace
