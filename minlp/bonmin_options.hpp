#pragma once
// The options of the Bonmin reference (run_bonmin.hpp): the record, its option table and
// the names Bonmin accepts for its algorithm and variable selection.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "minlp/assignment_relaxation.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {

struct BonminOptions {
  // Bonmin's own names: B-BB (NLP branch-and-bound), B-Hyb, B-OA, B-QG, B-iFP, B-Ecp. All
  // but B-BB rely on outer approximation, which assumes convexity; on this problem they
  // may fail or return wrong "optimal" orders, and the result says what they returned.
  std::string algorithm = "B-BB";
  double time_limit_s = 0.0;  // wall clock for Bonmin's search; 0 = none. bonmin.time_limit too.
  long node_limit = 0;        // bonmin.node_limit; 0 = none
  RelaxationSetup setup;      // S and minimum phase duration, as for the in-house search
  MeshOptions mesh;           // refinement of the re-solve of Bonmin's best order
  // bonmin.variable_selection. Bonmin's default, strong-branching, spent 373 s at the
  // root of LIN-12A in an independent run (most-fractional: 7 s), so it is not ours.
  std::string variable_selection = "most-fractional";
  // Starting point of the root NLP: the spline guess along this order (waypoint ids;
  // empty = ascending ids), b as start_assignment says.
  std::vector<int> start_order;
  AssignmentStart start_assignment = AssignmentStart::Uniform;
  // bonmin.cutoff: nodes whose relaxation value reaches it are pruned, so only better
  // orders are found (e.g. the heuristic's energy); 0 = none.
  double cutoff = 0.0;
  // Bonmin's primal heuristics: as Bonmin sets them for the algorithm (for B-BB the
  // NLP feasibility pump and the MIP-fractional dive, at the root), or none. On the
  // 12-waypoint instances the pump alone can take minutes before the first node.
  enum class Heuristics { BonminDefault, None } heuristics = Heuristics::BonminDefault;
  bool bonmin_log = true;  // Bonmin's own log lines (its stdout) go to stderr; else nowhere

  // Throws InputError naming the option when a value is out of its range.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
};
// The setup's options beside its own, the mesh's under "mesh". Not in it: start_order
// (a visit order, checked against the instance) and bonmin_log (the command line's
// --quiet).
const OptionTable<BonminOptions>& bonmin_option_table();

// The names accepted for BonminOptions::algorithm and ::variable_selection.
const std::vector<std::string>& bonmin_algorithms();
const std::vector<std::string>& bonmin_variable_selections();
const char* to_string(BonminOptions::Heuristics heuristics);

}  // namespace multigoal
