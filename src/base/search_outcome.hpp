#pragma once
// How a search over visit orders ended: one vocabulary for the multi-start, the local
// search, the baselines that search (random, exhaustive), bnb and Bonmin. A result's
// `status` stays the status of the NLP solve of the order it returns (is there a
// trajectory, is its energy accurate); the outcome says whether the search that chose
// that order ran to its end, so that a search cut short by a limit never reads as done.

#include <string>

namespace multigoal {

enum class SearchOutcome {
  Complete,     // ended by its own rule: bnb's or Bonmin's tree exhausted (relative to
                // relaxations solved locally: not a proof), every candidate of the
                // multi-start solved, the local search's stopping rule, every order drawn
  TimeLimit,    // stopped by its wall-clock limit
  NodeLimit,    // stopped by its node limit
  SolveLimit,   // stopped by its budget of NLP solves (the local search's --ls-max-solves)
  SolverLimit,  // stopped by a limit of the outside solver's own (Bonmin)
  Interrupted,  // SIGINT/SIGTERM
  Failed,       // the search itself failed (Bonmin's error, its worker died)
};

const char* to_string(SearchOutcome outcome);  // "complete", "time_limit", ...
// Inverse of to_string; throws std::invalid_argument on an unknown name.
SearchOutcome search_outcome_from_string(const std::string& name);

}  // namespace multigoal
