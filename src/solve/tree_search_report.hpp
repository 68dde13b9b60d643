#pragma once
// The report of a tree search over orders, one type for bnb and Bonmin: what it closed,
// its bound and gap against the incumbent, when the incumbent came, and each search's own
// part (bnb's tree counts, restriction and size estimate; what Bonmin said).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/task_failure.hpp"
#include "solve/method_report.hpp"

namespace multigoal {

struct IncumbentRecord {
  double time_s = 0.0;  // since the search began
  double energy = 0.0;
  std::vector<int> order;
  std::string source;   // bnb: "multistart", "root search", "leaf", ...; empty for Bonmin
  long nodes = -1;      // bnb: nodes processed by then; -1 for Bonmin
};

// bnb's estimate of its tree's size from the closed leaves' weight (tree_size_estimate.hpp).
struct TreeEstimate {
  double nodes = 0.0;             // NaN: no leaf closed yet
  long closed_leaves = 0;
  double covered = 0.0;           // share of all orders the closed leaves hold
  double projected_time_s = 0.0;  // at the rate so far; NaN without an estimate
};

// The tree bnb searched (branch_and_bound.hpp).
struct BnbTreeRecord {
  long open_nodes = 0, pruned_nodes = 0, infeasible_nodes = 0, relaxation_failures = 0, exact_nodes = 0,
       nodes_below_cutoff = 0, orders_solved = 0;
  long tree_nodes = 0;       // created, the root included
  double root_bound = 0.0;   // the subset bound only; NaN: none
  std::optional<IncumbentRecord> shared_incumbent;  // from --incumbent-file, lower than its own
  nlohmann::json restriction;  // the restricted tree's record; null without one
  TreeEstimate estimate;
  std::string bound_note;
  nlohmann::json options = nlohmann::json::object();  // as asked, as data
  std::vector<TaskFailure> task_failures;
};

// Bonmin's own words (run_bonmin.hpp): its worker's reply as the outside program gave it,
// and the options it ran with.
struct BonminRecord {
  nlohmann::json reply = nlohmann::json::object();  // the file's "bonmin"
  nlohmann::json params = nlohmann::json::object();
};

struct TreeSearchReport : MethodReport {
  std::optional<long> nodes;      // processed; none when Bonmin said nothing about them
  double best_bound = 0.0;        // NaN: none
  double gap = 0.0;               // (incumbent - best_bound) / incumbent; NaN: none
  double time_to_incumbent_s = 0.0;  // NaN: no incumbent
  std::vector<IncumbentRecord> incumbent_history;
  // Whether best_bound is bnb's subset bound (fixed-order solves) rather than the value of
  // a relaxation solved locally (bnb --bound relaxation, Bonmin).
  bool subset_bound = false;
  std::optional<BnbTreeRecord> bnb;
  std::optional<BonminRecord> bonmin;

  void write_json(nlohmann::json& result) const override;
};

// The report of a result file of a tree search (its method bnb, bnb+multistart or bonmin);
// throws InputError naming the field.
TreeSearchReport tree_search_report_from_json(const nlohmann::json& result);
bool is_tree_search_method(const std::string& method);

}  // namespace multigoal
