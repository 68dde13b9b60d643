#pragma once
// A benchmark suite, as data (instances/suites/*.json): instances (files, or generator
// calls with seeds), methods (a multigoal subcommand and its arguments, optionally
// seeded, with a time limit), and the tasks they expand to. Format:
//
//   { "name": "smoke", "description": "...", "time_limit_s": 30,
//     "instances": [
//       {"group": "paper", "files": ["../LIN-12A.json"]},                 // relative to the suite file
//       {"group": "lattice", "generate": {"family": "lattice", "rows": 2, "cols": 4}, "seeds": [1, 2]} ],
//     "methods": [
//       {"name": "paper-order", "command": ["solve", "--order", "reference:paper-multistart"], "groups": ["paper"]},
//       {"name": "heuristic", "command": ["heuristic", "--jobs", "1"], "seeds": [1, 2], "time_limit_s": 60} ] }
//
// A task is (instance, method, seed): the child command line is
//   multigoal COMMAND... INSTANCE_FILE --time-limit T [--seed S] --out RESULT_FILE
// A method without "groups" runs on every instance; "seeds" gives one task per seed
// (passed as --seed), none: one task without --seed. An instance entry's "seeds" give one
// generated instance per seed. Instance names must be unique in a suite (give "name" in
// the generator call to tell two apart). Unknown keys are refused: a typo in a suite
// would otherwise silently change the benchmark.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/instance.hpp"
#include "model/instance_families.hpp"

namespace multigoal {

struct SuiteInstance {
  std::string name;           // the instance's name (unique in the suite)
  std::string group;          // default: "files" for files, the family name for generators
  std::string file;           // absolute or relative to the working directory; empty: generated
  std::optional<FamilySpec> generator;
  Instance instance;          // as loaded or generated (validated)
};

struct SuiteMethod {
  std::string name;                   // default: the command words joined by spaces
  std::vector<std::string> command;   // subcommand and its arguments
  std::vector<std::uint64_t> seeds;   // empty: one unseeded task per instance
  double time_limit_s = 0.0;
  std::vector<std::string> groups;    // empty: every instance
};

struct BenchTask {
  std::string key;            // stable text identifying the task within its suite
  int instance = 0;           // index into BenchSuite::instances
  int method = 0;             // index into BenchSuite::methods
  std::optional<std::uint64_t> seed;
};

struct BenchSuite {
  std::string name, description;
  std::string file;           // the suite file as given
  std::string hash;           // FNV-1a 64 (hex) of the suite file and every instance
  std::vector<SuiteInstance> instances;
  std::vector<SuiteMethod> methods;
  std::vector<BenchTask> tasks;   // instances outer, methods, seeds inner
};

// NAME or a path: an existing file is used as is; otherwise SUITE_DIR/NAME.json. Throws
// InputError saying where it looked.
std::string resolve_suite_path(const std::string& name_or_path, const std::string& suite_dir);
// Reads, validates and expands a suite; every instance is loaded or generated here, so a
// bad one is refused (InputError naming the suite entry) before any task runs.
BenchSuite load_suite(const std::string& path);
// The same from JSON already read; `base_dir` resolves relative instance files, `text`
// (the file's bytes) enters the hash.
BenchSuite suite_from_json(const nlohmann::json& j, const std::string& base_dir, const std::string& text);

// "instance|method|seed=S|COMMAND...|limit=T": changes whenever what the task runs does.
std::string task_key(const std::string& instance, const SuiteMethod& method, std::optional<std::uint64_t> seed);

}  // namespace multigoal
