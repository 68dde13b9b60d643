// Options kept as data (src/base/option_table.hpp): ranges, messages, JSON and command-line
// flags derived from one table, checked on a small record of this test's own and on
// every method's table.

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>

#include "baselines/order_baselines.hpp"
#include "cli/option_flags.hpp"
#include "heuristic/heuristic.hpp"
#include "heuristic/surrogate_study.hpp"
#include "minlp/branch_and_bound.hpp"
#include "minlp/run_bonmin.hpp"
#include "model/instance_families.hpp"
#include "reports/bench/bench_runner.hpp"
#include "reports/bench/slurm_array.hpp"
#include "reports/history_report.hpp"
#include "reports/report.hpp"
#include "solve/verify.hpp"

using namespace multigoal;
using nlohmann::json;

namespace {

enum class Colour { Red, Green };

struct Inner {
  double tolerance = 1e-3;
  int passes = 2;
};

struct Record {
  int count = 5;
  double share = 0.5;
  double limit_s = 0.0;
  bool fast = true;
  std::uint64_t seed = 7;
  std::string method = "a";
  Colour colour = Colour::Red;
  Inner inner;
  Inner hidden;
};

const OptionTable<Inner>& inner_table() {
  using namespace option_range;
  static const OptionTable<Inner> table =
      OptionTable<Inner>()
          .number("tolerance", "--tol", &Inner::tolerance, open_closed(0, 0.1), "Tolerance")
          .number("passes", "--passes", &Inner::passes, closed(1, 9), "Passes");
  return table;
}

const OptionTable<Record>& record_table() {
  using namespace option_range;
  static const OptionTable<Record> table =
      OptionTable<Record>()
          .number("count", "--count", &Record::count, closed(1, 10), "How many")
          .number("share", "--share", &Record::share, open(0, 1), "A share")
          .number("limit_s", "--limit", &Record::limit_s, at_least(1), "A limit", "none")
          .flag("fast", "--fast,!--slow", &Record::fast, "Fast or slow")
          .number("seed", "--seed", &Record::seed, any(), "Seed")
          .text("method", "--method", &Record::method, "Method", {"a", "b"})
          .choice("colour", "--colour", &Record::colour, {{"red", Colour::Red}, {"green", Colour::Green}}, "Colour")
          .nested(&Record::inner, inner_table(), "inner")
          .nested(&Record::hidden, inner_table(), "hidden", FlagFilter::none());
  return table;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Parses `args` (after the program name) into `record` through the derived flags.
void parse(Record& record, std::vector<std::string> args) {
  CLI::App app;
  cli::add_option_flags(&app, record_table(), record);
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
  app.parse(args);
}

// Every flag name of a table's entries ("--improve,!--paper-only" gives two).
std::vector<std::string> flag_names(const std::vector<std::string>& flags) {
  std::vector<std::string> names;
  for (const auto& flag : flags) {
    std::stringstream in(flag);
    std::string name;
    while (std::getline(in, name, ',')) names.push_back(name[0] == '!' ? name.substr(1) : name);
  }
  return names;
}

}  // namespace

TEST(OptionTable, RangesAreCheckedAndMessagesNameKeyFlagAndValue) {
  const auto& table = record_table();
  Record r;
  EXPECT_NO_THROW(table.validate(r));
  r.count = 11;
  std::string m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find("count (--count) must be in [1, 10], got 11"), std::string::npos) << m;
  r = {};
  r.share = 1.0;  // open at both ends
  m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find("share (--share) must be in (0, 1), got 1"), std::string::npos) << m;
  r = {};
  r.limit_s = 0.5;  // below the range, and not the 0 that means none
  m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find(">= 1; 0: none"), std::string::npos) << m;
  r.limit_s = 0.0;
  EXPECT_NO_THROW(table.validate(r));
  r.inner.tolerance = 0.0;
  m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find("inner.tolerance (--tol)"), std::string::npos) << m;
  r = {};
  r.hidden.passes = 0;  // no flag: named by its key alone
  m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find("hidden.passes must be in [1, 9], got 0"), std::string::npos) << m;
  r = {};
  r.method = "c";
  m = message_of([&] { table.validate(r); });
  EXPECT_NE(m.find("method (--method) must be one of a, b, got 'c'"), std::string::npos) << m;
  r = {};
  r.share = std::nan("");
  EXPECT_FALSE(message_of([&] { table.validate(r); }).empty()) << "NaN is in no range";
}

TEST(OptionTable, JsonHasEveryKeyNestedUnderItsRecord) {
  Record r;
  r.colour = Colour::Green;
  r.inner.passes = 4;
  const json j = record_table().to_json(r);
  const json expected = {{"count", 5},  {"share", 0.5},    {"limit_s", 0.0},  {"fast", true},
                         {"seed", 7},   {"method", "a"},   {"colour", "green"},
                         {"inner", {{"tolerance", 1e-3}, {"passes", 4}}},
                         {"hidden", {{"tolerance", 1e-3}, {"passes", 2}}}};
  EXPECT_EQ(j, expected) << j.dump();
}

TEST(OptionTable, FlagsAreDerivedAndBoundToTheRecord) {
  Record r;
  parse(r, {"--count", "3", "--slow", "--colour", "green", "--tol", "0.05", "--seed", "18446744073709551615",
            "--method", "b"});
  EXPECT_EQ(r.count, 3);
  EXPECT_FALSE(r.fast);
  EXPECT_EQ(r.colour, Colour::Green);
  EXPECT_DOUBLE_EQ(r.inner.tolerance, 0.05);
  EXPECT_EQ(r.seed, 18446744073709551615ull);
  EXPECT_EQ(r.method, "b");
  EXPECT_DOUBLE_EQ(r.hidden.tolerance, 1e-3);

  Record unknown;
  EXPECT_THROW(parse(unknown, {"--colour", "blue"}), CLI::ValidationError);
  Record hidden;
  EXPECT_THROW(parse(hidden, {"--passes", "3", "--passes", "4"}), CLI::ParseError) << "one --passes only";

  CLI::App app;
  Record shown;
  cli::add_option_flags(&app, record_table(), shown);
  const std::string help = app.help();
  EXPECT_NE(help.find("(>= 1; 0: none)"), std::string::npos) << help;
  EXPECT_NE(help.find("one of red, green"), std::string::npos) << help;
}

// Every method's table: its defaults pass, no key or flag is there twice, and to_json
// writes one value per entry.
template <class Record>
void expect_consistent(const char* name, const OptionTable<Record>& table) {
  SCOPED_TRACE(name);
  Record defaults;
  EXPECT_NO_THROW(table.validate(defaults));
  std::set<std::string> keys;
  std::vector<std::string> flags;
  for (const auto& e : table.entries()) {
    EXPECT_TRUE(keys.insert(e.spec.key).second) << "key twice: " << e.spec.key;
    EXPECT_FALSE(e.spec.help.empty()) << e.spec.key;
    if (!e.spec.flag.empty()) flags.push_back(e.spec.flag);
  }
  std::set<std::string> names;
  for (const auto& f : flag_names(flags)) EXPECT_TRUE(names.insert(f).second) << "flag twice: " << f;
  const json j = table.to_json(defaults);
  for (const auto& key : keys) {
    json::json_pointer pointer("/" + std::regex_replace(key, std::regex("\\."), "/"));
    EXPECT_TRUE(j.contains(pointer)) << key;
  }
}

TEST(OptionTable, EveryMethodTableIsConsistent) {
  expect_consistent("nlp", nlp_option_table());
  expect_consistent("mesh", mesh_option_table());
  expect_consistent("fixed_order", fixed_order_option_table());
  expect_consistent("candidates", candidate_option_table());
  expect_consistent("multistart", multistart_option_table());
  expect_consistent("neighbourhoods", neighbourhood_option_table());
  expect_consistent("local_search", local_search_option_table());
  expect_consistent("surrogate", surrogate_option_table());
  expect_consistent("heuristic", heuristic_option_table());
  expect_consistent("baseline", baseline_option_table());
  expect_consistent("relaxation_setup", relaxation_setup_option_table());
  expect_consistent("bnb", branch_and_bound_option_table());
  expect_consistent("bonmin", bonmin_option_table());
  expect_consistent("verify", verify_option_table());
  expect_consistent("history_thresholds", history_threshold_option_table());
  // The tools' options.
  expect_consistent("bench", bench_option_table());
  expect_consistent("slurm_array", slurm_array_option_table());
  expect_consistent("report", report_option_table());
  expect_consistent("family_spec", family_spec_option_table());
  expect_consistent("surrogate_study", surrogate_study_option_table());
}

TEST(OptionTable, ToolTablesSayEachOptionOnce) {
  // bench slurm passes the timing options on to bench: the same spec, flag and range.
  for (const char* key : {"kill_grace_s", "time_repeats", "short_task_s"}) {
    const OptionSpec& bench = bench_option_table().spec(key);
    const OptionSpec& slurm = slurm_array_option_table().spec(key);
    EXPECT_EQ(bench.flag, slurm.flag) << key;
    EXPECT_EQ(bench.range_text(), slurm.range_text()) << key;
    EXPECT_EQ(bench.help, slurm.help) << key;
  }
  SlurmArrayOptions s;
  s.out_dir = "/tmp";
  s.binary = "/bin/sh";
  s.shards = -1;
  EXPECT_NE(message_of([&] { s.validate(); }).find("shards (--shards) must be in [1, 10000]; 0: one per task"),
            std::string::npos)
      << message_of([&] { s.validate(); });
  // A generator spec's JSON keys are its family's options in the table, points as [x, y].
  for (Family f : {Family::Lattice, Family::Lines, Family::Random, Family::Ring}) {
    FamilySpec spec;
    spec.family = f;
    spec.name = "x";
    const json j = family_spec_to_json(spec);
    std::vector<std::string> keys = family_option_keys(f), written;
    for (const auto& [key, value] : j.items()) written.push_back(key);
    std::sort(keys.begin(), keys.end());
    EXPECT_EQ(written, keys) << to_string(f);
    for (const auto& key : keys) EXPECT_NO_THROW(family_spec_option_table().spec(key)) << key;
    EXPECT_TRUE(j.at("start").is_array());
    EXPECT_EQ(family_spec_from_json(j).seed, spec.seed);
  }
  FamilySpec ring;
  ring.family = Family::Ring;
  ring.radius = 0;
  EXPECT_NE(message_of([&] { ring.validate(); }).find("generate ring: radius (--radius) must be > 0"),
            std::string::npos)
      << message_of([&] { ring.validate(); });
  ring = {};
  ring.family = Family::Ring;
  ring.rows = 0;  // not an option of the ring
  EXPECT_NO_THROW(ring.validate());
}

TEST(OptionTable, ARecordsValidateUsesItsTable) {
  // The record's validate() and the table agree: a value the table refuses is refused by
  // the method, named by the flag the command line shows.
  const Instance instance = [] {
    Instance in;
    in.name = "tiny";
    in.t_final = 2.0;
    in.goal = {0.3, 0.3};
    in.waypoints = {{1, {0.5, 0.2}}, {2, {0.2, 0.5}}};
    return in;
  }();
  HeuristicOptions h;
  h.local_search.max_neighbours = -1;
  EXPECT_NE(message_of([&] { h.validate(instance); }).find("--ls-max-neighbours"), std::string::npos);
  h = {};
  h.multistart.solve.mesh.tolerance = 1.0;
  EXPECT_NE(message_of([&] { h.validate(instance); }).find("--mesh-tol"), std::string::npos);
  BranchAndBoundOptions b;
  b.jobs = -1;
  EXPECT_NE(message_of([&] { b.validate(instance); }).find("jobs (--jobs) must be in [1, 256]; 0: number of cores"),
            std::string::npos);
  BaselineOptions base;
  base.solve.nlp.time_limit_s = -1;
  EXPECT_NE(message_of([&] { base.validate(instance); }).find("solve.time_limit_s"), std::string::npos)
      << "the per-solve limit has no flag in the baseline: named by its key";
}
