// Benchmark suites, the SQLite history and its regression flags (reports/bench_*.hpp,
// reports/history_report.hpp), and `multigoal bench` / `report --db` as a user runs them.
// Killing and resuming a bench is in test_robustness.cpp.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "reports/bench/bench_history.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/bench/bench_suite.hpp"
#include "reports/history_report.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;

class Bench : public test_support::ScratchFixture<Bench> {
 public:
  static constexpr const char* kScratchName = "bench-test";
};

// Tasks a suite file should expand to, counted from its JSON alone.
std::size_t expected_tasks(const json& suite) {
  std::vector<std::string> groups;  // one entry per instance
  for (const auto& e : suite["instances"]) {
    const std::string fallback = e.contains("generate") ? e["generate"]["family"].get<std::string>() : "files";
    const std::string group = e.value("group", fallback);
    const std::size_t n = e.contains("files") ? e["files"].size() : e.contains("seeds") ? e["seeds"].size() : 1;
    groups.insert(groups.end(), n, group);
  }
  std::size_t tasks = 0;
  for (const auto& m : suite["methods"]) {
    const std::size_t seeds = m.contains("seeds") ? m["seeds"].size() : 1;
    for (const auto& g : groups) {
      const bool applies = !m.contains("groups") ||
                           std::find(m["groups"].begin(), m["groups"].end(), json(g)) != m["groups"].end();
      if (applies) tasks += seeds;
    }
  }
  return tasks;
}

TEST_F(Bench, RepositorySuitesLoadAndExpandAsTheirFilesSay) {
  std::set<std::string> subcommands;
  for (const char* name : {"smoke", "paper", "nightly"}) {
    const std::string file = kInstances + "/suites/" + name + ".json";
    const BenchSuite suite = load_suite(file);
    EXPECT_EQ(suite.name, name);
    std::ifstream in(file);
    EXPECT_EQ(suite.tasks.size(), expected_tasks(json::parse(in))) << name;
    std::set<std::string> keys;
    for (const auto& t : suite.tasks) EXPECT_TRUE(keys.insert(t.key).second) << "repeated key " << t.key;
    for (const auto& m : suite.methods) subcommands.insert(m.command.front());
  }
  // Every subcommand a suite names exists (a typo would make every one of its tasks fail).
  for (const auto& sub : subcommands) EXPECT_EQ(run(sub + " --help").code, 0) << sub;
}

TEST_F(Bench, SuiteMistakesAreRefusedNamingTheEntry) {
  const std::string lin = quote(kInstances + "/LIN-12A.json");
  const json good_instance = {{"file", kInstances + "/LIN-12A.json"}};
  const json good_method = {{"command", {"solve", "--order", "reference:paper-multistart"}}};
  auto suite = [&](json instances, json methods) {
    return json{{"name", "t"}, {"instances", instances}, {"methods", methods}};
  };
  const std::vector<std::pair<json, std::string>> cases = {
      {json{{"name", "t"}, {"instance", json::array({good_instance})}, {"methods", {good_method}}}, "instance: unknown key (did you mean \"instances\"?)"},
      {suite({good_instance}, {{{"command", {"solve", "--out", "x.json"}}}}), "--out is added by the runner"},
      {suite({good_instance}, {{{"command", {"heuristic"}}, {"groups", {"nope"}}}}), "no instance is in group 'nope'"},
      {suite({good_instance}, {{{"command", json::array()}}}), "methods[0].command"},
      {suite({good_instance}, {good_method, good_method}), "repeated"},
      {suite({good_instance, good_instance}, {good_method}), "two instances are named 'LIN-12A'"},
      {suite({{{"file", path("missing.json")}}}, {good_method}), "missing.json"},
      {suite({{{"generate", {{"family", "lattice"}, {"rows", 50}, {"spacing", 0.2}}}}}, {good_method}),
       "instances[0].generate"},
      {suite({{{"generate", {{"family", "ring"}, {"rows", 3}}}}}, {good_method}), "not a parameter of family ring"},
      {suite({{{"file", kInstances + "/LIN-12A.json"}, {"seeds", {1}}}}, {good_method}), "\"seeds\" only applies"},
      {suite({good_instance}, {{{"command", {"heuristic"}}, {"time_limit_s", -1}}}), "time_limit_s"},
  };
  for (const auto& [j, needle] : cases) {
    try {
      suite_from_json(j, ".", j.dump());
      ADD_FAILURE() << "accepted: " << j.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what() << "\n  expected: " << needle;
    }
  }
}

TEST_F(Bench, SuiteHashFollowsInstanceContentNotItsLayout) {
  json instance = json::parse(test_support::read_text(kInstances + "/LIN-12A.json"));
  const std::string file = path("hash-instance.json");
  const std::string text = R"({"name": "h", "instances": [{"file": ")" + file + R"("}],
                               "methods": [{"command": ["heuristic"]}]})";
  auto hash = [&]() { return suite_from_json(json::parse(text), ".", text).hash; };
  std::ofstream(file) << instance.dump(1);
  const std::string h1 = hash();
  std::ofstream(file) << instance.dump(4);  // same content, other layout
  EXPECT_EQ(hash(), h1);
  instance["t_final"] = 4.5;
  std::ofstream(file) << instance.dump(1);
  EXPECT_NE(hash(), h1);
}

TEST_F(Bench, HistoryStoresATaskOnceAndReadsItBack) {
  BenchHistory db(path("once.db"), true);
  RunRecord run;
  run.suite = "s";
  run.suite_hash = "abc";
  run.started_at = utc_now();
  run.tasks_total = 2;
  const std::int64_t id = db.begin_run(run);
  TaskRecord t;
  t.run_id = id;
  t.key = "I|m|seed=3|x|limit=1";
  t.instance = "I";
  t.method = "m";
  t.seed = 3;
  t.status = "optimal";
  t.energy = 1.25;
  t.order = {3, 1, 2};
  t.wall_time_s = 0.5;
  t.process_time_s = 0.75;
  t.nlp_solves = 4;
  db.record_task(t);
  EXPECT_THROW(db.record_task(t), std::runtime_error);
  const auto tasks = db.tasks(id);
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].order, t.order);
  EXPECT_EQ(*tasks[0].energy, 1.25);
  EXPECT_EQ(*tasks[0].seed, 3u);
  EXPECT_EQ(tasks[0].nlp_solves, 4);
  ASSERT_TRUE(db.last_unfinished_run("s"));
  EXPECT_EQ(db.last_unfinished_run("s")->tasks_recorded, 1);
  db.set_run_state(id, "complete", utc_now());
  EXPECT_FALSE(db.last_unfinished_run("s"));
}

TEST_F(Bench, UnwritableOrForeignDatabasesAreRefused) {
  EXPECT_THROW(BenchHistory("/nonexistent-folder/x.db", true), InputError);
  EXPECT_THROW(BenchHistory(write("text.db", "this is not a database, just text of some length\n"), true), InputError);
  EXPECT_THROW(BenchHistory(path("absent.db"), false), InputError);
  const auto r = run("bench --suite " + quote(kInstances + "/suites/smoke.json") + " --db /nonexistent-folder/x.db");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("[bench] run"), std::string::npos) << "no task may start: " << r.err;
  const auto rep = run("report --db " + quote(path("text.db")) + " --out " + quote(path("rep-bad")));
  EXPECT_EQ(rep.code, 2);
  EXPECT_NE(rep.err.find("--db"), std::string::npos) << rep.err;
}

// A row of method "m" for `instance` in run `run`: solved with `energy` (or failed without
// one) in `wall` seconds.
TaskRecord known_task(std::int64_t run, const std::string& instance, std::optional<double> energy, double wall,
                      const std::string& status = "optimal") {
  TaskRecord t;
  t.run_id = run;
  t.instance = instance;
  t.method = "m";
  t.key = instance + "|m";
  t.status = energy ? status : "failed";
  t.energy = energy;
  t.wall_time_s = wall;
  return t;
}

// `count` (1 or 2) complete runs of suite "s" (hash "h", commit c0ffee): their ids (the
// second 0 when count is 1).
std::pair<std::int64_t, std::int64_t> begin_known_runs(BenchHistory& db, int count) {
  RunRecord r;
  r.suite = "s";
  r.suite_hash = "h";
  r.commit = "c0ffee";
  r.started_at = utc_now();
  r.state = "complete";
  const std::int64_t first = db.begin_run(r);
  return {first, count > 1 ? db.begin_run(r) : 0};
}

// Two runs of suite "s" with known numbers, then one run of suite "t".
void fill_known_history(const std::string& file) {
  BenchHistory db(file, true);
  auto begin = [&db](const std::string& suite) {
    RunRecord r;
    r.suite = suite;
    r.suite_hash = "h";
    r.commit = "c0ffee";
    r.started_at = utc_now();
    r.state = "complete";
    return db.begin_run(r);
  };
  auto task = [&db](std::int64_t run, const std::string& instance, std::optional<double> energy, double time) {
    db.record_task(known_task(run, instance, energy, time));
  };
  const auto r1 = begin("s"), r2 = begin("s");
  task(r1, "same", 10.0, 1.0), task(r2, "same", 10.005, 1.2);              // +0.05%, +20%: nothing
  task(r1, "worse", 10.0, 1.0), task(r2, "worse", 10.02, 1.0);             // +0.2%: energy
  task(r1, "slower", 10.0, 1.0), task(r2, "slower", 10.0, 1.3);            // +30%: time
  task(r1, "tiny", 1.0, 0.05), task(r2, "tiny", 1.0, 0.09);                // +80% but 0.04 s: nothing
  task(r1, "broke", 10.0, 1.0), task(r2, "broke", std::nullopt, 0.1);      // solved -> failed
  task(r1, "fixed", std::nullopt, 1.0), task(r2, "fixed", 10.0, 5.0);      // failed -> solved: nothing
  task(r1, "dropped", 10.0, 1.0);                                          // not in run 2: nothing
  task(r2, "new", 10.0, 1.0);                                              // not in run 1: nothing
  task(r1, "better", 10.0, 1.0), task(r2, "better", 9.0, 0.5);             // better: nothing
  task(begin("t"), "other", 1.0, 1.0);
}

// A task whose instance changed between two runs (same name, another t_final) is not
// compared: its energy is of another problem. One whose instance is the same is.
TEST_F(Bench, TaskWhoseInstanceChangedIsNotCompared) {
  const std::string file = path("changed.db");
  {
    BenchHistory db(file, true);
    const auto [r1, r2] = begin_known_runs(db, 2);
    const Instance six = load_instance(kInstances + "/LIN-12A.json");
    Instance five = six;
    five.t_final = 5.0;
    ASSERT_NE(instance_fingerprint(six), instance_fingerprint(five));
    auto task = [&db](std::int64_t run, const std::string& name, const Instance& instance, double energy) {
      TaskRecord t = known_task(run, name, energy, 1.0);
      Result r;
      r.instance = instance;
      r.status = Status::Optimal;
      r.energy = energy;
      t.result_json = result_to_json(r).dump();
      db.record_task(t);
    };
    task(r1, "edited", six, 1.0), task(r2, "edited", five, 2.0);  // +100%, but another problem
    task(r1, "kept", six, 1.0), task(r2, "kept", six, 2.0);       // +100% on the same problem
  }
  const HistoryData d = build_history(BenchHistory(file, false), "s");
  std::map<std::string, const HistoryRow*> rows;
  for (const auto& row : d.rows) rows[row.instance] = &row;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows.at("edited")->regressions.empty());
  EXPECT_NE(rows.at("edited")->note.find("the instance changed"), std::string::npos) << rows.at("edited")->note;
  ASSERT_EQ(rows.at("kept")->regressions.size(), 1u);
  EXPECT_EQ(rows.at("kept")->regressions[0].kind, "energy");
}

TEST_F(Bench, RegressionFlagsOnKnownNumbers) {
  const std::string file = path("known.db");
  fill_known_history(file);
  const BenchHistory db(file, false);
  const HistoryData d = build_history(db, "s");
  ASSERT_EQ(d.runs.size(), 2u);
  std::map<std::string, std::vector<std::string>> kinds;
  for (const auto& row : d.rows)
    for (const auto& r : row.regressions) kinds[row.instance].push_back(r.kind);
  const std::map<std::string, std::vector<std::string>> expected{
      {"worse", {"energy"}}, {"slower", {"time"}}, {"broke", {"failed"}}};
  EXPECT_EQ(kinds, expected);
  EXPECT_EQ(d.regressions, 3);
  EXPECT_EQ(d.rows.size(), 9u);
  EXPECT_EQ(build_history(db, "").suite, "t");  // default: the latest run's suite
  EXPECT_EQ(build_history(db, "t").regressions, 0);
  EXPECT_THROW(build_history(db, "nope"), InputError);

  const auto fail = run("report --db " + quote(file) + " --suite s --out " + quote(path("rep-s")) +
                        " --fail-on-regression");
  EXPECT_EQ(fail.code, 3) << fail.err;
  EXPECT_NE(fail.out.find("REGRESSION worse m: energy +0.20%"), std::string::npos) << fail.out;
  const std::string html = test_support::read_text(path("rep-s") + "/index.html");
  EXPECT_NE(html.find("Benchmark history: suite s"), std::string::npos);
  EXPECT_NE(html.find("solved -&gt; failed"), std::string::npos);
  EXPECT_NE(test_support::read_text(path("rep-s") + "/index.md").find("time +30%"), std::string::npos);
  EXPECT_EQ(run("report --db " + quote(file) + " --suite s --out " + quote(path("rep-s2"))).code, 0);
  EXPECT_EQ(run("report --db " + quote(file) + " --suite t --out " + quote(path("rep-t")) + " --fail-on-regression").code, 0);
}

// The thresholds are options: a looser time threshold drops the +30% flag and keeps the
// others; a bad value exits 2 naming the option, before anything is written.
TEST_F(Bench, RegressionThresholdsAreOptions) {
  const std::string file = path("thresholds.db");
  fill_known_history(file);
  HistoryThresholds loose;
  loose.time_relative = 0.5;
  const HistoryData d = build_history(BenchHistory(file, false), "s", loose);
  EXPECT_EQ(d.regressions, 2);  // worse (energy), broke (failed)
  const auto out = run("report --db " + quote(file) + " --suite s --out " + quote(path("rep-loose")) +
                       " --time-threshold 0.5 --fail-on-regression");
  EXPECT_EQ(out.code, 3) << out.err;
  EXPECT_EQ(out.out.find("time +30%"), std::string::npos) << out.out;
  EXPECT_NE(out.out.find("energy +0.20%"), std::string::npos) << out.out;
  const auto strict = run("report --db " + quote(file) + " --suite s --out " + quote(path("rep-strict")) +
                          " --energy-threshold 0.0001 --fail-on-regression");
  EXPECT_NE(strict.out.find("REGRESSION same m: energy +0.05%"), std::string::npos) << strict.out;
  for (const char* bad : {"--time-threshold -1", "--time-floor nan", "--energy-threshold -0.1"}) {
    const auto r = run("report --db " + quote(file) + " --out " + quote(path("rep-bad")) + " " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("rep-bad")));
  }
}

// A task whose search stopped at its time limit is marked, and an energy regression on
// it says it is load-dependent; a result that says nothing, or is unreadable, is not.
TEST_F(Bench, TimeLimitedTasksAreMarked) {
  const std::string file = path("limited.db");
  {
    BenchHistory db(file, true);
    const auto [r1, r2] = begin_known_runs(db, 2);
    auto task = [&db](std::int64_t run, const std::string& instance, double energy, const std::string& result) {
      TaskRecord t = known_task(run, instance, energy, 20.0);
      t.result_json = result;
      db.record_task(t);
    };
    task(r1, "bnb", 10.0, R"({"termination": "time limit"})");
    task(r2, "bnb", 11.0, R"({"search_outcome": "time_limit"})");  // the field results have now
    task(r1, "ls", 10.0, R"({"local_search": {"stop_reason": "local optimum"}})");
    task(r2, "ls", 11.0, R"({"local_search": {"stop_reason": "time limit"}})");
    task(r1, "plain", 10.0, R"({"termination": "exhausted"})");
    task(r2, "plain", 11.0, "not json");
  }
  const HistoryData d = build_history(BenchHistory(file, false), "s");
  ASSERT_EQ(d.rows.size(), 3u);
  std::map<std::string, const HistoryRow*> by;
  for (const auto& row : d.rows) by[row.instance] = &row;
  EXPECT_TRUE(by["bnb"]->cells[0].time_limited && by["bnb"]->cells[1].time_limited);
  EXPECT_FALSE(by["ls"]->cells[0].time_limited);
  EXPECT_TRUE(by["ls"]->cells[1].time_limited);
  EXPECT_FALSE(by["plain"]->cells[0].time_limited || by["plain"]->cells[1].time_limited);
  for (const char* name : {"bnb", "ls", "plain"}) {
    ASSERT_EQ(by[name]->regressions.size(), 1u) << name;
    EXPECT_EQ(by[name]->regressions[0].kind, "energy") << name;
    const bool marked = by[name]->regressions[0].text.find("load-dependent") != std::string::npos;
    EXPECT_EQ(marked, std::string(name) != "plain") << by[name]->regressions[0].text;
  }
  EXPECT_NE(history_section(d).markdown.find("11.000000 (limit) / 20.00 s"), std::string::npos);
}

// Time flags on a noisy machine (numbers as measured here: a second run of the smoke suite
// beside two busy loops doubled wall times, CPU times stayed within 10%, and bnb at its
// 10-s limit got half the CPU): wall time alone flags nothing that CPU time does not
// confirm, a task's own measured spread widens its threshold, another node is not
// compared, and a time-limited search that got less CPU is not compared on energy.
TEST_F(Bench, TimeFlagsHoldOnANoisyMachine) {
  const std::string file = path("noisy.db");
  {
    BenchHistory db(file, true);
    const auto [r1, r2] = begin_known_runs(db, 2);
    struct Time {
      double wall, cpu;
      std::vector<double> samples = {};
      std::string node = "n1";
    };
    auto task = [&db](std::int64_t run, const std::string& instance, double energy, Time t,
                      const std::string& result = "{}") {
      TaskRecord row = known_task(run, instance, energy, t.wall);
      row.cpu_time_s = t.cpu;
      row.time_samples = t.samples;
      row.node = t.node;
      row.result_json = result;
      db.record_task(row);
    };
    task(r1, "loaded", 1.0, {1.0, 1.0}), task(r2, "loaded", 1.0, {2.0, 1.05});        // waited: no flag
    task(r1, "slower", 1.0, {1.0, 1.0}), task(r2, "slower", 1.0, {1.6, 1.6});         // worked longer: flag
    task(r1, "noisy", 1.0, {1.0, 1.0, {0.9, 1.0, 1.1}}),                              // spread 20%: allowed 60%
        task(r2, "noisy", 1.0, {1.5, 1.5, {1.5, 1.4, 1.6}});                          // +50%: no flag
    task(r1, "moved", 1.0, {1.0, 1.0}), task(r2, "moved", 1.0, {3.0, 3.0, {}, "n2"});  // another node
    const std::string limited = R"({"termination": "time limit"})";
    task(r1, "starved", 5.0, {10.0, 9.5}, limited), task(r2, "starved", 19.4, {10.0, 4.9}, limited);
    task(r1, "fed", 5.0, {10.0, 9.5}, limited), task(r2, "fed", 6.0, {10.0, 9.4}, limited);
  }
  const HistoryData d = build_history(BenchHistory(file, false), "s");
  std::map<std::string, const HistoryRow*> by;
  for (const auto& row : d.rows) by[row.instance] = &row;
  auto kinds = [&](const std::string& name) {
    std::vector<std::string> k;
    for (const auto& r : by.at(name)->regressions) k.push_back(r.kind);
    return k;
  };
  EXPECT_TRUE(kinds("loaded").empty());
  EXPECT_EQ(kinds("slower"), std::vector<std::string>{"time"});
  EXPECT_NE(by.at("slower")->regressions[0].text.find("CPU 1.00 s -> 1.60 s; allowed 25%"), std::string::npos)
      << by.at("slower")->regressions[0].text;
  ASSERT_TRUE(by.at("noisy")->noise);
  EXPECT_NEAR(*by.at("noisy")->noise, 0.2 / 1.0, 1e-12);  // the wider of (1.1-0.9)/1.0 and (1.6-1.4)/1.5
  EXPECT_TRUE(kinds("noisy").empty());
  EXPECT_TRUE(kinds("moved").empty());
  EXPECT_NE(by.at("moved")->note.find("ran on n1, now on n2"), std::string::npos) << by.at("moved")->note;
  EXPECT_TRUE(kinds("starved").empty());
  EXPECT_NE(by.at("starved")->note.find("less CPU (9.50 s -> 4.90 s)"), std::string::npos) << by.at("starved")->note;
  EXPECT_EQ(kinds("fed"), std::vector<std::string>{"energy"});
  EXPECT_EQ(d.regressions, 2);

  // With a spread factor of 1 the noisy task's allowance is 25% again: flagged.
  HistoryThresholds tight;
  tight.spread_factor = 1.0;
  const HistoryData t = build_history(BenchHistory(file, false), "s", tight);
  for (const auto& row : t.rows)
    if (row.instance == "noisy") {
      EXPECT_EQ(row.regressions.size(), 1u);
    }
}

// The run pair's own noise, measured over its tasks, sets the least time threshold: on a
// noisy pair (log ratios +-0.2: sigma 0.30, threshold +143%) +50% on one task is no flag; on a quiet pair +40% is; a
// whole run slower in wall and CPU time is one run flag, in wall time alone none.
TEST_F(Bench, RunToRunNoiseSetsTheTimeThreshold) {
  struct Case {
    std::string name;
    double spread;       // every task's ratio is exp(+-spread), alternating
    double drift;        // all ratios times this
    bool cpu_follows;    // CPU times change as wall times do
    int task_flags, run_flags;
  };
  const std::vector<Case> cases = {{"noisy", 0.2, 1.0, true, 0, 0},
                                   {"quiet", 0.01, 1.0, true, 1, 0},
                                   {"slower-build", 0.01, 1.4, true, 42, 1},
                                   {"loaded-machine", 0.01, 1.4, false, 0, 0}};
  for (const Case& c : cases) {
    const std::string file = path("run-noise-" + c.name + ".db");
    {
      BenchHistory db(file, true);
      const auto [r1, r2] = begin_known_runs(db, 2);
      auto task = [&db](std::int64_t run, const std::string& name, double wall, double cpu) {
        TaskRecord t;
        t.run_id = run;
        t.instance = name;
        t.method = "m";
        t.key = name + "|m";
        t.status = "optimal";
        t.energy = 1.0;
        t.wall_time_s = wall;
        t.cpu_time_s = cpu;
        t.node = "n";
        db.record_task(t);
      };
      for (int k = 0; k < 41; ++k) {  // 21 at -spread, 20 at +spread: with the changed task the median is 0
        const double ratio = c.drift * std::exp(k % 2 ? c.spread : -c.spread);
        task(r1, "t" + std::to_string(k), 2.0, 2.0);
        task(r2, "t" + std::to_string(k), 2.0 * ratio, c.cpu_follows ? 2.0 * ratio : 2.0);
      }
      const double jump = c.name == "noisy" ? 1.5 : 1.4;  // the one task that changed
      task(r1, "changed", 2.0, 2.0);
      task(r2, "changed", 2.0 * jump * c.drift, c.cpu_follows ? 2.0 * jump * c.drift : 2.0);
    }
    const HistoryData d = build_history(BenchHistory(file, false), "s");
    ASSERT_TRUE(d.run_sigma && d.run_drift) << c.name;
    EXPECT_EQ(d.run_noise_tasks, 42) << c.name;
    EXPECT_NEAR(*d.run_drift, c.drift, 0.02 * c.drift) << c.name;
    int task_flags = 0;
    for (const auto& row : d.rows) task_flags += static_cast<int>(row.regressions.size());
    EXPECT_EQ(task_flags, c.task_flags) << c.name;
    EXPECT_EQ(d.run_regression.has_value(), c.run_flags == 1) << c.name;
    EXPECT_EQ(d.regressions, c.task_flags + c.run_flags) << c.name;
  }
}

// A history written by an older multigoal (schema version 1) is upgraded when opened:
// its runs are whole-suite runs, its tasks ran on their run's machine.
TEST_F(Bench, VersionOneHistoriesAreUpgradedInPlace) {
  const std::string file = path("v1.db");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
    const char* v1 = R"(
      CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
      CREATE TABLE runs(id INTEGER PRIMARY KEY, suite TEXT NOT NULL, suite_file TEXT NOT NULL,
        suite_hash TEXT NOT NULL, commit_id TEXT NOT NULL, binary TEXT NOT NULL, machine TEXT NOT NULL,
        cpu TEXT NOT NULL, cores INTEGER NOT NULL, jobs INTEGER NOT NULL, started_at TEXT NOT NULL, ended_at TEXT,
        state TEXT NOT NULL CHECK(state IN ('running', 'interrupted', 'complete')), tasks_total INTEGER NOT NULL);
      CREATE TABLE tasks(id INTEGER PRIMARY KEY, run_id INTEGER NOT NULL REFERENCES runs(id),
        task_key TEXT NOT NULL, instance TEXT NOT NULL, method TEXT NOT NULL, seed INTEGER, command TEXT NOT NULL,
        status TEXT NOT NULL, energy REAL, visit_order TEXT NOT NULL, wall_time_s REAL, process_time_s REAL NOT NULL,
        nlp_solves INTEGER NOT NULL, exit_code INTEGER NOT NULL, started_at TEXT NOT NULL, ended_at TEXT NOT NULL,
        error TEXT NOT NULL, result_json TEXT, UNIQUE(run_id, task_key));
      INSERT INTO meta VALUES('schema_version', '1');
      INSERT INTO runs VALUES(1, 's', 's.json', 'h', 'c0ffee', 'mg', 'oldbox', 'cpu', 2, 2,
        '2026-11-01T00:00:00Z', '2026-11-01T01:00:00Z', 'complete', 1);
      INSERT INTO tasks VALUES(1, 1, 'k', 'i', 'm', NULL, '[]', 'optimal', 1.5, '1 2', 0.5, 0.6, 3, 0,
        '2026-11-01T00:00:00Z', '2026-11-01T00:00:01Z', '', NULL);)";
    ASSERT_EQ(sqlite3_exec(db, v1, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  {
    const BenchHistory h(file, false);
    const auto runs = h.runs();
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(runs[0].shard_index, 0);
    EXPECT_EQ(runs[0].shard_count, 1);
    EXPECT_EQ(runs[0].merged_shards, 0);
    const auto tasks = h.tasks(1);
    ASSERT_EQ(tasks.size(), 1u);
    EXPECT_EQ(tasks[0].node, "oldbox");
    EXPECT_EQ(tasks[0].energy, std::optional<double>(1.5));
    EXPECT_FALSE(tasks[0].cpu_time_s);
  }
  BenchHistory again(file, true);  // opens as version 2 now; new rows carry the new columns
  TaskRecord t;
  t.run_id = 1;
  t.key = "k2";
  t.status = "optimal";
  t.node = "newbox";
  t.cpu_time_s = 0.25;
  again.record_task(t);
  EXPECT_EQ(again.tasks(1).back().cpu_time_s, std::optional<double>(0.25));
}

// An energy whose mesh was not refined to tolerance is marked in the history.
TEST_F(Bench, InaccurateEnergiesAreMarked) {
  const std::string file = path("inaccurate.db");
  {
    BenchHistory db(file, true);
    const auto run = begin_known_runs(db, 1).first;
    for (const char* status : {"optimal", "inaccurate"}) {
      TaskRecord t = known_task(run, status, 5.0, 1.0, status);
      t.result_json = "{}";
      db.record_task(t);
    }
  }
  const std::string md = history_section(build_history(BenchHistory(file, false), "s")).markdown;
  EXPECT_NE(md.find("5.000000 (inaccurate) / 1.00 s"), std::string::npos) << md;
  EXPECT_EQ(md.find("5.000000 (inaccurate) / 1.00 s"), md.rfind("5.000000 (inaccurate) / 1.00 s")) << md;
  EXPECT_NE(md.find("5.000000 / 1.00 s"), std::string::npos) << md;
}

TEST_F(Bench, HistorySectionJoinsTheResultReport) {
  const std::string file = path("joined.db");
  fill_known_history(file);
  const std::string result = path("tiny.json");
  ASSERT_EQ(run("solve " + quote(std::string(MULTIGOAL_INSTANCES_DIR) + "/../tests/fixtures/report/tiny-2.json") +
                " --order 1,2 --quiet --out " + quote(result))
                .code,
            0);
  const auto r = run("report " + quote(result) + " --no-plots --db " + quote(file) + " --suite s --out " +
                     quote(path("rep-joined")));
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string html = test_support::read_text(path("rep-joined") + "/index.html");
  EXPECT_NE(html.find("Results per instance"), std::string::npos);
  EXPECT_NE(html.find("<h2 id=\"history\">Benchmark history: suite s</h2>"), std::string::npos);
  EXPECT_NE(html.find("href=\"#history\""), std::string::npos);
  EXPECT_TRUE(fs::exists(path("rep-joined") + "/history.csv"));
}

TEST_F(Bench, AFailingSubcommandIsAFailedRowAndTheRunGoesOn) {
  const std::string suite = write("failing.json", R"({
    "name": "failing", "time_limit_s": 30,
    "instances": [{"file": ")" + kInstances + R"(/LIN-12A.json"}],
    "methods": [
      {"name": "unknown", "command": ["no-such-subcommand"]},
      {"name": "bad-order", "command": ["solve", "--order", "reference:no-such-order"]},
      {"name": "good", "command": ["solve", "--order", "reference:paper-multistart"]},
      {"name": "cut", "command": ["bnb", "--jobs", "1", "--incumbent", "multistart", "--node-limit", "2"]}]})");
  const std::string db = path("failing.db");
  const auto r = run("bench --suite " + quote(suite) + " --db " + quote(db));
  EXPECT_EQ(r.code, 0) << r.err;
  const BenchHistory history(db, false);
  const auto runs = history.runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].state, "complete");
  std::map<std::string, TaskRecord> by_method;
  for (const auto& t : history.tasks(runs[0].id)) by_method[t.method] = t;
  ASSERT_EQ(by_method.size(), 4u);
  EXPECT_EQ(by_method["unknown"].status, "failed");
  EXPECT_EQ(by_method["unknown"].exit_code, 2);
  // The row carries the child's own complaint (the tail of its stderr).
  EXPECT_NE(by_method["unknown"].error.find("no result file (exit code 2)"), std::string::npos) << by_method["unknown"].error;
  EXPECT_NE(by_method["unknown"].error.find("subcommand"), std::string::npos) << by_method["unknown"].error;
  EXPECT_EQ(by_method["bad-order"].status, "failed");
  EXPECT_NE(by_method["bad-order"].error.find("no-such-order"), std::string::npos) << by_method["bad-order"].error;
  EXPECT_EQ(by_method["good"].status, "optimal");
  EXPECT_TRUE(by_method["good"].energy);
  EXPECT_FALSE(by_method["good"].result_json.empty());
  EXPECT_FALSE(json::parse(by_method["good"].result_json).contains("trajectory"));
  // A search stopped by its node limit, with the multi-start's order solved: never "optimal".
  EXPECT_EQ(by_method["cut"].status, "node_limit (order optimal)");
  EXPECT_TRUE(by_method["cut"].energy);
}

TEST_F(Bench, ResumeRefusesASuiteThatChangedSinceTheRunBegan) {
  const std::string suite = write("changing.json", R"({"name": "changing",
    "instances": [{"file": ")" + kInstances + R"(/LIN-12A.json"}],
    "methods": [{"command": ["solve", "--order", "reference:paper-multistart"]}]})");
  const std::string db = path("changing.db");
  {
    BenchHistory history(db, true);
    RunRecord r;
    r.suite = "changing";
    r.suite_hash = "0000000000000000";
    r.started_at = utc_now();
    history.begin_run(r);  // left "running", as a killed bench leaves it
  }
  const auto r = run("bench --suite " + quote(suite) + " --db " + quote(db) + " --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("changed since run 1"), std::string::npos) << r.err;
}

TEST_F(Bench, GenerateWritesAReadableInstanceOrExitsTwoNamingTheOption) {
  const auto ok = run("generate lines --lines 2 --points-per-line 5 --seed 4 --out " + quote(path("gen.json")));
  EXPECT_EQ(ok.code, 0) << ok.err;
  const Instance in = load_instance(path("gen.json"));
  EXPECT_EQ(in.waypoints.size(), 10u);
  EXPECT_EQ(in.name, "lines-2x5-seed4");
  const auto to_stdout = run("generate ring --points 6");
  EXPECT_EQ(to_stdout.code, 0) << to_stdout.err;
  EXPECT_EQ(instance_from_json(json::parse(to_stdout.out)).waypoints.size(), 6u);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"generate lattice --rows 0", "rows"},
      {"generate lattice --rows 9 --cols 9 --spacing 0.3", "change spacing"},
      {"generate random --r-min 0", "r_min"},
      {"generate ring --centre 1,x", "--centre"},
      {"generate random --out /nonexistent-folder/g.json", "cannot write"},
      {"generate hexagon", "hexagon"},
  };
  for (const auto& [args, word] : bad) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << args << "\n" << r.err;
  }
}

// A stand-in for multigoal that overruns every time limit: the runner stops it with
// SIGTERM after limit + grace, and with SIGKILL when it ignores SIGTERM.
TEST_F(Bench, ATaskOverrunningItsTimeLimitIsStoppedAndRecordedAsFailed) {
  const std::string text = R"({"name": "overrun", "time_limit_s": 0.5,
    "instances": [{"file": ")" + kInstances + R"(/LIN-12A.json"}], "methods": [{"command": ["anything"]}]})";
  const BenchSuite suite = suite_from_json(json::parse(text), ".", text);
  const std::vector<std::pair<std::string, int>> cases = {{"exec sleep 30", 128 + SIGTERM},
                                                          {"trap '' TERM; exec sleep 30", 128 + SIGKILL}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string script = write("sleeper" + std::to_string(k) + ".sh", "#!/bin/sh\n" + cases[k].first + "\n");
    fs::permissions(script, fs::perms::owner_all);
    BenchOptions options;
    options.db_path = path("overrun" + std::to_string(k) + ".db");
    options.binary = script;
    options.kill_grace_s = 0.5;
    const BenchOutcome out = run_bench(suite, options);
    EXPECT_EQ(out.recorded, 1);
    EXPECT_EQ(out.failed, 1);
    const BenchHistory history(options.db_path, false);
    const auto tasks = history.tasks(out.run_id);
    ASSERT_EQ(tasks.size(), 1u);
    EXPECT_EQ(tasks[0].status, "failed");
    EXPECT_EQ(tasks[0].exit_code, cases[k].second) << cases[k].first;
    EXPECT_NE(tasks[0].error.find(k == 0 ? "stopped with SIGTERM" : "killed (SIGKILL)"), std::string::npos)
        << tasks[0].error;
  }
}

}  // namespace
