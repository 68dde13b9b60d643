#pragma once
// One status type for every solver outcome in the project. Exit codes derive from it in
// the command line only.

#include <string>

namespace multigoal {

enum class Status {
  Optimal,           // converged to the requested tolerance
  Acceptable,        // converged to Ipopt's looser "acceptable" tolerance
  Infeasible,        // the solver reports the constraints locally infeasible
  IterationLimit,    // stopped at the iteration limit without convergence
  TimeLimit,         // stopped by the wall-clock limit without convergence
  NumericalFailure,  // restoration failure, too small steps, NaN/Inf, other errors
  Interrupted,       // stopped by the user (SIGINT/SIGTERM)
  NotRun,            // never attempted (e.g. refused before starting)
};

const char* to_string(Status status);
// Inverse of to_string; throws std::invalid_argument on an unknown name.
Status status_from_string(const std::string& name);

// Whether the reported point satisfies the constraints to the solver's tolerance and
// so can be used as a trajectory.
inline bool has_solution(Status s) { return s == Status::Optimal || s == Status::Acceptable; }

}  // namespace multigoal
