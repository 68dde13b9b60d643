#include "minlp/bonmin_options.hpp"

#include <algorithm>

#include "base/number_format.hpp"

namespace multigoal {

const std::vector<std::string>& bonmin_algorithms() {
  static const std::vector<std::string> names = {"B-BB", "B-Hyb", "B-OA", "B-QG", "B-iFP", "B-Ecp"};
  return names;
}

const std::vector<std::string>& bonmin_variable_selections() {
  static const std::vector<std::string> names = {
      "most-fractional",      "strong-branching",      "reliability-branching", "qp-strong-branching",
      "lp-strong-branching",  "nlp-strong-branching",  "osi-simple",            "osi-strong", "random"};
  return names;
}

const char* to_string(BonminOptions::Heuristics heuristics) {
  return heuristics == BonminOptions::Heuristics::None ? "none" : "bonmin";
}

const OptionTable<BonminOptions>& bonmin_option_table() {
  using namespace option_range;
  using O = BonminOptions;
  using H = BonminOptions::Heuristics;
  using A = AssignmentStart;
  static const OptionTable<O> table =
      OptionTable<O>()
          .text("algorithm", "--algorithm", &O::algorithm,
                "Bonmin's algorithm; all but B-BB use outer approximation, which assumes convexity: on this problem "
                "they may fail or stop at a wrong order",
                bonmin_algorithms())
          .text("variable_selection", "--variable-selection", &O::variable_selection,
                "Bonmin's branching variable selection", bonmin_variable_selections())
          .choice("heuristics", "--heuristics", &O::heuristics,
                  {{to_string(H::BonminDefault), H::BonminDefault}, {to_string(H::None), H::None}},
                  "bonmin (Bonmin's own for the algorithm; B-BB: feasibility pump and MIP dive at the root, which "
                  "can take minutes on 12 waypoints) or none")
          .number("time_limit_s", "--time-limit", &O::time_limit_s, at_least(0),
                  "Wall-clock limit for Bonmin's search [s]; the re-solve of its order comes after", "none")
          .number("node_limit", "--node-limit", &O::node_limit, closed(1, INT_MAX), "Bonmin's node limit", "none")
          .nested(&O::setup, relaxation_setup_option_table(), "")
          .nested(&O::mesh, mesh_option_table(), "mesh")
          .number("cutoff", "--cutoff", &O::cutoff, at_least(0),
                  "Bonmin's cutoff: prune nodes whose relaxation reaches this energy (e.g. a heuristic's)", "none")
          .choice("start_assignment", "--start-assignment", &O::start_assignment,
                  {{"uniform", A::Uniform}, {"permutation", A::Permutation}},
                  "b of the root NLP's start: uniform (1/N) or the permutation of --start-order");
  return table;
}

void BonminOptions::validate(const Instance& instance) const {
  bonmin_option_table().validate(*this);
  if (!start_order.empty()) {
    try {
      check_visit_order(instance, start_order);
    } catch (const InputError& e) {
      throw InputError(std::string("start_order (--start-order): ") + e.what());
    }
  }
  check_min_phase_duration(instance, setup.min_phase_duration);
}

nlohmann::json BonminOptions::to_json() const {
  nlohmann::json j = bonmin_option_table().to_json(*this);
  j["start_order"] = start_order;
  return j;
}

}  // namespace multigoal
