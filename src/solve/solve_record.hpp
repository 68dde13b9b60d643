#pragma once
// What a fixed-order solve asked for and what ran: the NLP solver's figures and the mesh
// refinement's record, the `solver` object of a result (docs/formats.md, Result). Typed so
// that the stages that read it (verify, the searches, the summaries) need no key names;
// the JSON keys are the file's.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/status.hpp"

namespace multigoal {

// How mesh refinement ended (docs/numerics.md, Mesh refinement).
enum class MeshOutcome {
  Met,                 // every phase's estimate within tolerance
  Off,                 // refinement off: a uniform mesh, its accuracy not checked
  NotSolved,           // the first solve found no solution, nothing to refine
  SegmentCap,          // the phases over tolerance are at the segment cap
  PassCap,             // the pass cap was reached over tolerance
  TimeLimit,           // the time limit left no time for another pass
  Interrupted,         // a stop request between passes
  RefinedSolveFailed,  // a refined pass found no solution; the last converged one is kept
};

// One solve of the refinement: the mesh it ran on and its solution's error estimate.
struct MeshPass {
  std::vector<int> segments;  // per phase
  double energy = 0.0;
  int iterations = 0;
  double max_drift_m = 0.0;
  double energy_gap_relative = 0.0;
  double worst_ratio = 0.0;  // the worst phase's estimate over tolerance (NaN: unknown)
  double limit_violation_relative = 0.0;
  int phases_over = 0;
};

struct MeshRecord {
  MeshOutcome outcome = MeshOutcome::Off;
  Status refined_status = Status::NotRun;  // of the failed pass, for RefinedSolveFailed
  double tolerance = 0.0;
  double worst_ratio = 0.0;    // of the last pass estimated (NaN: none was)
  std::vector<int> segments;   // the mesh of the returned solution
  int cold_restarts = 0;
  std::vector<MeshPass> passes;
};

// "met", "pass_cap", ..., "refined_solve_<status>".
std::string to_string(const MeshRecord& mesh);

// With position limits, the two branch guesses that were solved and which was kept.
struct BranchChoice {
  bool nearest_chosen = false;
  Status instance_status = Status::NotRun, nearest_status = Status::NotRun;
  double instance_energy = 0.0, nearest_energy = 0.0;  // NaN without a solution
};

struct SolveRecord {
  std::string name;          // "ipopt"; empty when no NLP ran (an unsolved search result)
  std::string ipopt_status;  // Ipopt's own return status
  int iterations = 0;        // over all passes
  int inertia_corrections = 0;  // of those, the iterations whose step needed one (NlpSummary)
  std::string initial_guess; // "given", "surrogate" or "spline"
  double objective = 0.0;
  double constraint_violation = 0.0;
  int variables = 0, constraints = 0;  // of the last pass's NLP
  double solve_time_s = 0.0;
  nlohmann::json options = nlohmann::json::object();  // the options as asked, as data
  std::optional<MeshRecord> mesh;
  std::optional<BranchChoice> branches;
};

nlohmann::json solve_record_to_json(const SolveRecord& record);
// Throws InputError naming the field on a wrong type or an unknown key.
SolveRecord solve_record_from_json(const nlohmann::json& j);

// One line for people about a mesh record, e.g. "tolerance 1e-05 met after 2 passes,
// segments 3-6 per phase (worst phase at 0.41 of tolerance)".
std::string describe_mesh(const MeshRecord& mesh);

}  // namespace multigoal
