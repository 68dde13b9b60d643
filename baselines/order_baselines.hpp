#pragma once
// Simple ordering baselines: visit orders from geometry alone (shortest Euclidean path,
// least total turning angle, nearest neighbour, seeded random), each then solved by the
// fixed-order optimiser, and exhaustive enumeration of every order for small instances.
//
// Ties. The dynamic programmes and nearest neighbour break ties deterministically: at each
// position of the order the smallest waypoint id is taken among the choices that keep the
// optimum (within kLengthTieTolerance_m or kAngleTieTolerance_rad at that step), so among
// (numerically) equal optima the answer is the lexicographically smallest order of ids.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "baselines/baseline_report.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

// Held-Karp keeps one double per (set, last waypoint): 2^20 * 20 * 8 B = 168 MB at the
// limit, well under a second of work. One more waypoint doubles both.
constexpr int kMaxHeldKarpWaypoints = 20;
// 8! = 40320 fixed-order solves (about 0.1-0.3 s each at 8 waypoints); 9! = 362880 is
// beyond what a baseline should spend.
constexpr int kMaxExhaustiveWaypoints = 8;
// Beyond this the turning-angle table's index arithmetic is not attempted at all
// (its memory estimate is astronomically beyond any limit long before).
constexpr int kMaxMinTurnWaypoints = 30;
// 2 GiB: the turning-angle table for up to 21 waypoints (1.94 GB; 20: 0.88 GB; the
// paper's 18: 0.18 GB); 22 waypoints would need 4.3 GB.
constexpr std::size_t kDefaultMinTurnMemoryLimit = std::size_t{2} << 30;

constexpr double kLengthTieTolerance_m = 1e-12;
constexpr double kAngleTieTolerance_rad = 1e-9;

// Euclidean length of start -> order -> goal, summed from the start.
double path_length(const Instance& instance, const std::vector<int>& order);

// Exactly shortest path start -> every waypoint -> goal (Held-Karp dynamic programming).
// Throws InputError beyond kMaxHeldKarpWaypoints.
std::vector<int> shortest_path_order(const Instance& instance);

// Bytes the turning-angle table needs for n waypoints: a double for each (set S, last
// i in S, previous p in S \ {i}, or the start when S = {i}) stored as |S|^2 entries per
// set, n (n + 1) 2^(n - 2) doubles in all, plus 2^n offsets.
double min_turn_memory_estimate(int waypoints);
// Exactly least total turning angle (dynamic programming over set, last and previous
// point; the same definition as total_turning_angle in heuristic/candidate_orders.hpp,
// the turn at the last waypoint towards the goal included). Throws InputError when its
// table would exceed `memory_limit_bytes`.
std::vector<int> min_turn_order(const Instance& instance, std::size_t memory_limit_bytes);

// From the start, repeatedly the nearest waypoint not yet visited (ties to the smaller id).
std::vector<int> nearest_neighbour_order(const Instance& instance);

// A uniformly random permutation of the ids: Fisher-Yates over the ids in ascending order,
// driven by SplitMix64(seed) with unbiased (rejection) integer draws.
std::vector<int> random_order(const Instance& instance, std::uint64_t seed);
// `count` orders drawn one after another from the same stream; the first is random_order(seed).
std::vector<std::vector<int>> random_orders(const Instance& instance, std::uint64_t seed, int count);

// Every permutation of the ids in lexicographic order. Throws InputError beyond
// kMaxExhaustiveWaypoints.
std::vector<std::vector<int>> all_orders(const Instance& instance);

// The refusals of shortest_path_order, min_turn_order and all_orders, without the work:
// each throws the same InputError the method would.
void check_shortest_path_fits(const Instance& instance);
void check_min_turn_fits(const Instance& instance, std::size_t memory_limit_bytes);
void check_exhaustive_fits(const Instance& instance);

// The method names `run_baseline` accepts (reference:NAME for any NAME the instance has).
const std::vector<std::string>& baseline_method_names();

struct BaselineOptions {
  std::string method = "shortest-path";  // see baseline_method_names()
  std::uint64_t seed = 20261214;         // random
  int count = 10;                        // random: orders drawn and solved
  int jobs = 0;                          // worker processes (random, exhaustive); 0 = cores
  double time_limit_s = 0.0;             // whole run, wall clock; 0 = none
  double memory_limit_mib = kDefaultMinTurnMemoryLimit >> 20;  // min-turn table
  double progress_interval_s = 5.0;      // exhaustive: seconds between progress lines
  FixedOrderOptions solve;               // every fixed-order solve

  // Throws InputError naming the option, an unknown method (listing the valid ones), a
  // missing reference order (listing the instance's), and every refusal for this
  // instance's size (Held-Karp, exhaustive, min-turn memory), before any work.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;  // jobs as resolved (resolve_jobs)
  std::size_t memory_limit_bytes() const { return static_cast<std::size_t>(memory_limit_mib * 1048576.0); }
};
// Its own options; the solve's under "solve" (its per-solve time limit is not on the
// command line: --time-limit is the whole run's).
const OptionTable<BaselineOptions>& baseline_option_table();

using BaselineProgress = std::function<void(const std::string&)>;

// Runs the method and returns a Result with method "baseline:<name>" (e.g.
// "baseline:shortest-path", "baseline:reference:paper-bonmin"): the order solved by
// solve_fixed_order, and a BaselineReport: how the order was found (ordering time, path
// length and turning angle, what shortest-path and min-turn minimised), the options, and
// for random and exhaustive what became of every order (counts, the best ten, for random
// every draw and the floor's best, median and worst).
// Random and exhaustive solve in worker processes. When their time limit or an
// interrupt stops them before every order was solved, the status is time_limit or
// interrupted (no energy, no trajectory: the answer is not the method's answer), "order"
// is the best order found so far and the report's best_found holds its energy.
Result run_baseline(const Instance& instance, const BaselineOptions& options, const BaselineProgress& progress = {},
                    const StopToken& stop = StopToken::signals());

}  // namespace multigoal
