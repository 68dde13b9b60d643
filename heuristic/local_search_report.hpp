#pragma once
// The report of the multi-start followed by the local search (local_search.hpp): the
// multi-start's own report, the paper's answer before the search, every improvement the
// search accepted and its counts; with joint limits, the search without them that chose
// the starts (heuristic.hpp).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/status.hpp"
#include "base/task_failure.hpp"
#include "heuristic/multistart_report.hpp"
#include "solve/method_report.hpp"

namespace multigoal {

struct Improvement {
  double time_s = 0.0;  // since the local search began
  double energy = 0.0;
  std::vector<int> order;
  std::string move;     // "2-opt", "or-opt", "swap", "perturbation", ...
  std::string stage;
  int nlp_solves = 0, surrogate_evaluations = 0;  // by then
  int neighbour_rank = 0;  // its place in the ranked neighbour list; 0: not from one
};

struct LocalSearchStats {
  int nlp_solves = 0, orders_solved = 0, steps = 0, local_optima = 0, perturbations = 0;
  // How it ended: a SearchOutcome's name when a limit or an interrupt stopped it, else
  // its own rule ("local optimum and 3 perturbations without improvement").
  std::string stop_reason;
  int surrogate_evaluations = 0;
  double surrogate_time_s = 0.0;
  std::vector<int> accepted_ranks;
  int surrogate_search_orders = 0, screened_out = 0, surrogate_guesses = 0, surrogate_pool = 0;
  double wall_time_s = 0.0;
  nlohmann::json options;  // as asked, as data
  std::vector<TaskFailure> task_failures;
};

// A result summed up in a few fields: the paper's answer, the search without limits.
struct StageSummary {
  Status status = Status::NotRun;
  double energy = 0.0;  // NaN without a solution
  std::vector<int> order;
  int nlp_solves = 0;
  double wall_time_s = 0.0;
};

struct LimitedSearchRecord {
  StageSummary unlimited_search;
  int starts_solved = 0, starts_feasible = 0, starts_infeasible = 0;
};

// What the second half of a search gained: the trend a search stopped by its clock was on,
// so that a user sees whether a longer limit would pay. A rate, not a promise: the gains of
// an iterated local search come ever more slowly.
struct RecentGain {
  double window_s = 0.0;       // the last half of the search's time
  double relative_gain = 0.0;  // (best energy then - best energy at the end) / best then
  // The same ratio kept for a minute: 1 - (1 - relative_gain)^(60 / window_s).
  double per_minute = 0.0;
};

struct LocalSearchReport : MethodReport {
  MultistartReport starts;      // the first stage's, its keys at the top level as its own
  StageSummary paper_faithful;  // the multi-start's answer, before the local search
  std::vector<Improvement> improvements;
  LocalSearchStats stats;
  int surrogate_evaluations = 0;
  std::optional<LimitedSearchRecord> limits;

  // Both stages' lost tasks under "task_failures", the local search's marked with its stage.
  void write_json(nlohmann::json& result) const override;
  // From the improvements; none without a start energy or a search time.
  std::optional<RecentGain> recent_gain() const;
};

}  // namespace multigoal
