#pragma once
// One result type for every method, written as the JSON contract of
// docs/formats.md, Result. A method's own fields are its typed report (method_report.hpp).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/search_outcome.hpp"
#include "base/status.hpp"
#include "collocation/sampled_trajectory.hpp"
#include "model/instance.hpp"
#include "solve/method_report.hpp"
#include "solve/solve_record.hpp"

namespace multigoal {

struct Result {
  Instance instance;
  std::string method = "fixed-order";
  Status status = Status::NotRun;      // of the NLP solve of `order` (status.hpp)
  // How the search that chose `order` ended; none for a single fixed-order solve.
  std::optional<SearchOutcome> search;
  std::vector<int> order;              // waypoint ids in visit order
  double energy = 0.0;                 // integral of tau1^2 + tau2^2 [N^2 m^2 s]
  std::vector<double> passage_times;   // one per waypoint, in visit order [s]
  // The elbow branch the motion is on at each visit (sign of sin q2 there); empty when
  // there is no solution.
  std::vector<Elbow> visit_elbows;
  double wall_time_s = 0.0;
  int nlp_solves = 0;
  SolveRecord solver;                  // what the NLP solve of `order` asked for and did
  SampledTrajectory trajectory;        // empty when there is no solution
  // Where a fixed-order solve's order came from when it was named ("reference:NAME"), so
  // that tables tell a handed-in order from one a method found; empty otherwise.
  std::string order_source;
  // The method's own report (multi-start, local search, tree search, baseline), read
  // through report_as<T>; none for a single fixed-order solve. Read back from a file: a
  // tree search's only (the report and the tree merge use it).
  std::shared_ptr<const MethodReport> report;
};

// A result without a solution: no energy (NaN, written null), no trajectory; `order` is
// what it would have solved (empty when there was none).
Result unsolved_result(const Instance& instance, std::vector<int> order, Status status);

// A result's status as tables and progress lines show it: the status of its order's NLP
// solve, and for a search cut short (search_outcome other than complete) the outcome
// first, so that a search stopped by a limit never reads as optimal:
// "time_limit (order optimal)".
std::string status_label(const Result& result);

nlohmann::json result_to_json(const Result& result);
// Throws InputError naming the field when the file does not follow the contract. The
// keys of a method's report are not read back, but a tree search's (tree_search_report.hpp).
Result result_from_json(const nlohmann::json& j);
// The same for a result written without its instance (a worker's reply, solve_task.hpp):
// `instance` is the one it was solved on, checked against its fingerprint when it has one.
Result result_from_json(const nlohmann::json& j, const Instance& instance);
Result load_result(const std::string& path);

// A number as JSON, or null when it is not finite (JSON has no infinity): which infinity a
// null stands for is the field's convention.
nlohmann::json finite_or_null(double v);
// Writes atomically (temporary file, then rename) so that an interrupted write never
// leaves a truncated result. Throws InputError when the path cannot be written.
void write_json_file(const std::string& path, const nlohmann::json& j);
// The JSON in `path`; throws InputError naming `what` ("result file", "certificate") and
// the path when it is a folder, cannot be read or is not JSON.
nlohmann::json read_json_file(const std::string& path, const std::string& what);
// As write_json_file, but a failed write keeps the text in a rescue file that the
// InputError's message names (file_write.hpp).
void write_json_file_or_rescue(const std::string& path, const nlohmann::json& j);

}  // namespace multigoal
