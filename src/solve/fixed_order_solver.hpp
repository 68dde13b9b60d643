#pragma once
// The fixed-order trajectory optimiser: given an instance and a visit order, the
// energy-optimal motion through the waypoints in that order, with free passage times.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "base/run_control.hpp"
#include "collocation/transcription.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/result.hpp"

namespace multigoal {

// Mesh refinement (docs/numerics.md, Mesh refinement): after the first solve, phases whose error
// estimate (mesh_refinement.hpp) is over `tolerance` get more segments and the problem is
// solved again from the previous solution, until every phase meets it (status optimal or
// acceptable) or a cap stops it (status inaccurate).
struct MeshOptions {
  bool refine = true;
  double tolerance = 1e-5;  // relative: drift / (l1 + l2) per phase, energy gap / energy
  int max_passes = 5;       // solves in all, the first included
  int max_segments = 48;    // per phase (a first pass on more keeps its count)
  // Joint limits: the largest excess of the interpolant over a limit between the
  // collocation points, relative to the limit (mesh_refinement.hpp).
  double limit_tolerance = 5e-4;

  // Throws InputError naming the option.
  void validate() const;
  nlohmann::json to_json() const;
};
const OptionTable<MeshOptions>& mesh_option_table();

// Where a solve without a given start point begins. Both are the spline through the
// inverse-kinematics points; they differ in its phase durations.
enum class DurationGuess {
  Surrogate,  // the energy surrogate's optimised durations (energy_surrogate.hpp): on the
              // paper instances 5-8x fewer Ipopt iterations, the same optima (docs/numerics.md, Speed)
  Spline      // a minimum-jerk profile along the path (the transcription's own)
};
const char* to_string(DurationGuess guess);

// The elbow branch at each visit of the initial guess (docs/limits.md).
enum class BranchGuess {
  Instance,  // the instance's elbow branch wherever a configuration within the limits fits
  Nearest,   // at each visit the configuration nearest the previous one, on either branch
  Best,      // with position limits: both of the above, the better result kept; without: Instance
};
const char* to_string(BranchGuess guess);

struct FixedOrderOptions {
  int segments = 3;                 // S, collocation segments per phase of the first pass
  DurationGuess guess = DurationGuess::Surrogate;
  BranchGuess branches = BranchGuess::Best;
  double min_phase_duration = 0.02; // [s], lower bound on the time between two visits
  // Trajectory samples written to the result; 0 = chosen from the mesh: at least 4001 and
  // at least 16 per segment of the shortest segment, so that verify's linear interpolation
  // of the torque between samples stays far below its tolerances on any length of motion.
  int samples = 0;
  MeshOptions mesh;                 // refinement after the first solve
  NlpOptions nlp;                   // tolerance, iteration and wall-clock limits (all passes)

  // Throws InputError naming the option when a value is out of range for `instance`.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};
// Its own options, the mesh's under "mesh" and the NLP's beside them.
const OptionTable<FixedOrderOptions>& fixed_order_option_table();

// Shortens options.nlp.time_limit_s to what is left until `deadline` (monotonic_seconds;
// 0 = none). Returns false, leaving the options alone, when the deadline has passed.
bool limit_to_deadline(FixedOrderOptions& options, double deadline);

// Solves the order (waypoint ids) and fills a Result with method "fixed-order". Throws
// InputError on a bad order or options; a solver failure is a status, not an exception.
// A stop requested on `stop` ends it with status interrupted (the last pass's point kept
// when it had one).
Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const StopToken& stop = StopToken::signals());

// The same solve from `start` instead of the spline guess (its duals too when
// options.nlp.warm_start is set; start = nullptr: the spline guess). When `solution` is
// given it receives Ipopt's last primal-dual point of the first pass (on the uniform mesh
// of options.segments, which warm starts of other orders build on), also when the solve
// did not converge. The result's energy and trajectory are those of the last pass, whose
// primal point `final_x` receives when given (on the mesh of solver.mesh.segments).
Result solve_fixed_order(const Instance& instance, const std::vector<int>& order, const FixedOrderOptions& options,
                         const NlpPoint* start, NlpPoint* solution, std::vector<double>* final_x = nullptr,
                         const StopToken& stop = StopToken::signals());

// Fills r.trajectory (options.samples, or automatic) and r.passage_times from `final_x`,
// the last pass's primal point of r's solve, on the mesh that pass solved on
// (r.solver.mesh.segments). Workers solve with few samples and send final_x; the parent
// samples only the result it keeps.
void sample_solution(const Instance& instance, const FixedOrderOptions& options, const std::vector<double>& final_x,
                     Result& r);

// The number of trajectory samples for options.samples = 0 on a solved mesh.
int automatic_sample_count(const FixedOrderTranscription& problem, const double* x);

// The transcription setup solve_fixed_order uses for `order` (no checks).
TranscriptionSetup fixed_order_setup(const Instance& instance, const std::vector<int>& order,
                                     const FixedOrderOptions& options);

}  // namespace multigoal
