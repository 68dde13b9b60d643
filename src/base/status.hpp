#pragma once
// One status type for every solver outcome in the project. Exit codes derive from it in
// the command line only.

#include <string>

namespace multigoal {

enum class Status {
  Optimal,           // converged to the requested tolerance, on a mesh that meets its tolerance
  Acceptable,        // converged to Ipopt's looser "acceptable" tolerance, mesh within tolerance
  Inaccurate,        // converged, but the mesh error estimate is still over its tolerance
                     // (refinement stopped by its pass or segment cap, a time limit, or a
                     // refined solve that failed): a trajectory, not a trustworthy energy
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
// so can be used as a trajectory (for Inaccurate: on its own, too coarse, mesh).
inline bool has_solution(Status s) {
  return s == Status::Optimal || s == Status::Acceptable || s == Status::Inaccurate;
}
// Whether the energy can be trusted too: a solution on a mesh that met its tolerance (or
// one solved with refinement off, which says so in solver.mesh). Best-known energies and
// gaps are taken over these only.
inline bool is_accurate(Status s) { return s == Status::Optimal || s == Status::Acceptable; }
// Whether a solution (status a, energy ea) ranks before (b, eb) when a search picks its best:
// an accurate energy before an inaccurate one whatever the numbers say, then the lower energy.
inline bool ranks_before(Status a, double ea, Status b, double eb) {
  if (is_accurate(a) != is_accurate(b)) return is_accurate(a);
  return ea < eb;
}

}  // namespace multigoal
