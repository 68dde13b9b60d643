#pragma once
// Helpers shared by several test files: small instances built in code, and shell
// quoting for tests that run the `multigoal` binary.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "heuristic/candidate_orders.hpp"  // SplitMix64
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {
// A result as its file has it: the tests of a method's report read the keys it writes.
inline nlohmann::json file_fields(const Result& r) { return result_to_json(r); }
}  // namespace multigoal

namespace multigoal::test_support {

// The paper's start and goal, default robot (l1 = l2 = 1: reachable for 0 < |p| <= 2).
inline Instance make_instance(const std::string& name, const std::vector<Vec2>& points, double t_final = 2.0) {
  Instance in;
  in.name = name;
  in.start = {1.0843, 0.459365};
  in.goal = {0.637747, 0.174476};
  in.elbow = Elbow::Down;
  in.t_final = t_final;
  int id = 1;
  for (const Vec2& p : points) in.waypoints.push_back({id++, p});
  return in;
}

// n points drawn uniformly from the box [-0.3, 1.2] x [0.1, 0.8] (the paper's workspace
// region) and kept when 0.4 <= |p| <= 1.8 (well inside the reachable annulus, away from
// the singular rim) and at least 0.1 m from each other and from start and goal.
inline Instance random_instance(std::uint64_t seed, int n, double t_final = 2.0) {
  SplitMix64 rng(seed);
  const Vec2 start{1.0843, 0.459365}, goal{0.637747, 0.174476};
  auto far = [](const Vec2& a, double x, double y) { return std::hypot(a[0] - x, a[1] - y) >= 0.1; };
  std::vector<Vec2> points;
  while (static_cast<int>(points.size()) < n) {
    const double x = -0.3 + 1.5 * rng.uniform(), y = 0.1 + 0.7 * rng.uniform();
    const double r = std::hypot(x, y);
    if (r < 0.4 || r > 1.8 || !far(start, x, y) || !far(goal, x, y)) continue;
    if (std::all_of(points.begin(), points.end(), [&](const Vec2& p) { return far(p, x, y); }))
      points.push_back({x, y});
  }
  return make_instance("random-" + std::to_string(n) + "-seed" + std::to_string(seed), points, t_final);
}

// Every order's energy (inf when the solve fails), by solve_fixed_order one by one.
inline std::map<std::vector<int>, double> all_orders(const Instance& in) {
  std::vector<int> ids;
  for (const auto& w : in.waypoints) ids.push_back(w.id);
  std::sort(ids.begin(), ids.end());
  FixedOrderOptions o;
  o.samples = 2;
  std::map<std::vector<int>, double> energies;
  do {
    const Result r = solve_fixed_order(in, ids, o);
    energies[ids] = has_solution(r.status) ? r.energy : std::numeric_limits<double>::infinity();
  } while (std::next_permutation(ids.begin(), ids.end()));
  return energies;
}

// The least of `energies` (all_orders) over the orders that begin with `prefix`.
inline double least_completion(const std::map<std::vector<int>, double>& energies, const std::vector<int>& prefix) {
  double least = std::numeric_limits<double>::infinity();
  for (const auto& [order, energy] : energies)
    if (std::equal(prefix.begin(), prefix.end(), order.begin())) least = std::min(least, energy);
  return least;
}

// s in single quotes for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One run of a command line through /bin/sh: exit code, captured output, duration.
struct CommandRun {
  int code = -1;
  std::string out, err;
  double seconds = 0.0;
};

// A new empty folder multigoal-NAME-XXXXXX in the temporary directory; throws when none
// can be made.
// Scratch folders go when the test process that made them exits, so that repeated runs
// do not fill the temporary folder; MULTIGOAL_KEEP_SCRATCH=1 keeps them for a look. Only
// the process that made a folder removes it (a forked child that exits normally must not).
struct ScratchFolders {
  std::vector<std::pair<std::filesystem::path, pid_t>> made;
  ~ScratchFolders() {
    if (std::getenv("MULTIGOAL_KEEP_SCRATCH")) return;
    for (const auto& [dir, owner] : made) {
      std::error_code ec;
      if (owner == ::getpid()) std::filesystem::remove_all(dir, ec);
    }
  }
};
inline void remove_at_exit(const std::filesystem::path& dir) {
  static ScratchFolders folders;
  folders.made.emplace_back(dir, ::getpid());
}

inline std::filesystem::path make_scratch(const std::string& name) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("multigoal-" + name + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  remove_at_exit(pattern);
  return pattern;
}

// Runs `MULTIGOAL_BINARY args`, capturing stdout and stderr through files in `scratch`.
inline CommandRun run_multigoal(const std::filesystem::path& scratch, const std::string& args) {
  static int counter = 0;
  const std::filesystem::path out = scratch / ("stdout" + std::to_string(counter)),
                              err = scratch / ("stderr" + std::to_string(counter));
  ++counter;
  const std::string command =
      quote(MULTIGOAL_BINARY) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
  const auto began = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  CommandRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// A fixture whose tests share one scratch folder, made before the first test of the
// suite and removed after the last; Derived names it (static constexpr kScratchName).
template <class Derived>
class ScratchFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = make_scratch(Derived::kScratchName); }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::string write(const std::string& name, const std::string& text) {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  static CommandRun run(const std::string& args) { return run_multigoal(dir_, args); }
  static inline std::filesystem::path dir_;
};

}  // namespace multigoal::test_support
