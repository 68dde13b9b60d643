#pragma once
// The report of an ordering baseline (order_baselines.hpp): how its order was found and,
// for the methods that solve many orders (random, exhaustive), what became of them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/status.hpp"
#include "base/task_failure.hpp"
#include "solve/method_report.hpp"

namespace multigoal {

struct OrderEnergy {
  std::vector<int> order;
  double energy = 0.0;
  Status status = Status::NotRun;
};

// Every draw of the random baseline: the floor an ordering method should beat.
struct RandomDraw {
  int draw = 0;  // from 1
  std::vector<int> order;
  Status status = Status::NotRun;
  double energy = 0.0;  // NaN without a solution
  int iterations = 0;
  double solve_time_s = 0.0;
  std::string failure;
};

struct RandomFloor {
  std::uint64_t seed = 0;
  int count = 0, solved = 0, failed = 0;
  double best = 0.0, median = 0.0, worst = 0.0;  // over the solved draws; NaN: none solved
  std::vector<RandomDraw> draws;
};

// The orders of random and exhaustive.
struct OrderBatchRecord {
  int total = 0, evaluated = 0, solved = 0, failed = 0;
  std::vector<TaskFailure> task_failures;
  std::vector<OrderEnergy> best_orders;     // lowest energy first
  // A batch a limit cut short: the best order so far (none: nothing solved yet).
  bool cut_short = false;
  std::optional<OrderEnergy> best_found;
  std::optional<RandomFloor> random;
};

struct BaselineReport : MethodReport {
  std::string method;
  double ordering_time_s = 0.0;  // NaN: not measured (a reference order)
  double path_length = 0.0, turning_angle = 0.0;  // of the result's order
  // What shortest-path and min-turn minimised, and its value; empty for the others.
  std::string objective;
  double objective_value = 0.0;
  std::optional<std::uint64_t> table_bytes;  // min-turn's table estimate
  std::optional<std::uint64_t> seed;         // random
  std::optional<int> count;                  // random
  nlohmann::json params;                     // the options, as data
  std::optional<OrderBatchRecord> batch;

  void write_json(nlohmann::json& result) const override;
};

}  // namespace multigoal
