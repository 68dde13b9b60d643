#include "base/search_outcome.hpp"

#include <stdexcept>

namespace multigoal {

namespace {
constexpr SearchOutcome kAll[] = {SearchOutcome::Complete,   SearchOutcome::TimeLimit,   SearchOutcome::NodeLimit,
                                  SearchOutcome::SolveLimit, SearchOutcome::SolverLimit, SearchOutcome::Interrupted,
                                  SearchOutcome::Failed};
}  // namespace

const char* to_string(SearchOutcome outcome) {
  switch (outcome) {
    case SearchOutcome::Complete: return "complete";
    case SearchOutcome::TimeLimit: return "time_limit";
    case SearchOutcome::NodeLimit: return "node_limit";
    case SearchOutcome::SolveLimit: return "solve_limit";
    case SearchOutcome::SolverLimit: return "solver_limit";
    case SearchOutcome::Interrupted: return "interrupted";
    case SearchOutcome::Failed: return "failed";
  }
  return "failed";
}

SearchOutcome search_outcome_from_string(const std::string& name) {
  for (SearchOutcome o : kAll)
    if (name == to_string(o)) return o;
  throw std::invalid_argument("unknown search outcome '" + name + "'");
}

}  // namespace multigoal
