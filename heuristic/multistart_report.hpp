#pragma once
// The multi-start's report (multistart.hpp): every candidate order it evaluated, how the
// candidate list was made, and what it ran with. The local search and bnb take their starts
// from its candidates.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/status.hpp"
#include "base/task_failure.hpp"
#include "heuristic/candidate_orders.hpp"
#include "solve/method_report.hpp"

namespace multigoal {

struct CandidateRecord {
  int rank = 0;              // by turning angle, from 1; 0 for an order not from the list
  std::string origin;        // for rank 0: "seed", "unlimited-search"; empty otherwise
  std::vector<int> order;
  double turning_angle = 0.0;  // NaN: not from the list
  Status status = Status::NotRun;
  double energy = 0.0;         // NaN without a solution
  std::string failure;         // why a task was lost or skipped; empty otherwise
  int iterations = -1;         // -1: not solved here (a lost or skipped task, a seed)
  int inertia_corrections = -1;  // of those iterations (NlpSummary), -1 likewise
  int nlp_solves = -1;
  double first_pass_energy = 0.0;  // on the first, uniform mesh; NaN: none
  int mesh_passes = 0;
  double solve_time_s = 0.0;   // NaN: not solved
};

struct CandidateListSummary {
  CandidateSummary list;   // segments found, orders generated, distinct
  int evaluated = 0;
  int infeasible = 0, unsolved = 0;
};

struct MultistartReport : MethodReport {
  nlohmann::json params;   // the options, as data
  std::uint64_t seed = 0;
  int best_rank = -1;      // of the result's order; -1: none solved
  CandidateListSummary summary;
  std::vector<CandidateRecord> candidates;
  std::vector<TaskFailure> task_failures;

  void write_json(nlohmann::json& result) const override;
  // The keys of `write_json` but the task failures (which a search of stages merges).
  void write_fields(nlohmann::json& result) const;
};

nlohmann::json candidate_to_json(const CandidateRecord& c);

}  // namespace multigoal
