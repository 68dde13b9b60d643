#pragma once
// Beyond the paper: improvement of the multi-start's orders by local search over visit
// orders (README, "Order improvement"). Every neighbour (order_moves.hpp) is solved by
// the fixed-order NLP in worker processes, from the spline guess with the energy
// surrogate's phase durations (`guess`; the warm start from the current solution,
// warm_start.hpp, took ~7x more Ipopt iterations where measured).
//
// - Starts: the best `starts` distinct orders the multi-start solved, best first.
// - Step: the distinct neighbours of the current order not solved before, ranked cheap
//   first (by default: the surrogate_pool shortest by workspace path length, ordered by
//   the energy surrogate, then the rest by path length), at most max_neighbours of
//   them, are solved in batches (batch, 2 batch, 4 batch, 8 batch, ...); the best of the
//   first batch that lowers the energy by more than min_improvement (relative) becomes
//   the current order. Batches are cut from the ranked list, not by the number of
//   workers, so the search visits the same orders for any --jobs.
// - A local optimum: no improving neighbour among them.
// - Surrogate searches: from the best order of the starts, surrogate_searches iterated
//   local searches on the surrogate alone (milliseconds per order, in the workers, a
//   fixed number with seeds from `seed`); the orders they end at are solved and
//   descended from by NLP. On LAT-18 this finds an order 35% below the multi-start's
//   that the NLP perturbations alone reached only with some seeds.
// - Iterated local search: then a random double bridge of the best order (seeded by
//   `seed`), solved, a descent from there, and the best kept; until
//   `restarts` perturbations in a row found nothing better, or the time limit.
// - A cache of every order solved: none is solved twice.
// A time limit or SIGINT ends the search with the best order so far; only they make a
// run depend on the machine.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fixed_order_solver.hpp"
#include "multistart.hpp"  // ProgressSink
#include "energy_surrogate.hpp"
#include "order_moves.hpp"
#include "result.hpp"

namespace multigoal {

// How neighbours are ranked before they are solved, cheapest-looking first.
enum class NeighbourRanking {
  Surrogate,   // the surrogate_pool shortest (workspace path length) by the energy
               // surrogate (energy_surrogate.hpp), then the others by path length
  Length,      // workspace path length
  Turning,     // total turning angle (the paper's step 5 criterion)
  Enumeration  // as enumerated: 2-opt, or-opt, swap
};
const char* to_string(NeighbourRanking ranking);
// Throws InputError naming the option on an unknown name.
NeighbourRanking neighbour_ranking_from_string(const std::string& name);

// Where the NLP of a neighbour starts.
enum class InitialGuess {
  Surrogate,  // the spline guess with the surrogate's optimised durations: ~6 Ipopt
              // iterations per neighbour of the best LAT-18 and LIN-18B orders
  Warm,       // the current solution, mapped (warm_start.hpp): ~44
  Spline      // the transcription's own guess (minimum-jerk durations): ~55
};
const char* to_string(InitialGuess guess);
InitialGuess initial_guess_from_string(const std::string& name);  // InputError naming the option

struct LocalSearchOptions {
  NeighbourhoodOptions neighbourhoods;
  NeighbourRanking ranking = NeighbourRanking::Surrogate;
  // Neighbours estimated by the surrogate per step (Surrogate ranking); 0: 1100 / N
  // within [20, 60], since an estimate costs more with more waypoints (README).
  int surrogate_pool = 0;
  // Surrogate-only iterated local searches run from the starts' best order (Surrogate
  // ranking; 0: none), each with this many surrogate evaluations (0: 360000 / N^2 within
  // [100, 2000], about 3 s); the orders they end at are solved and improved by NLP.
  int surrogate_searches = 2;
  int surrogate_budget = 0;
  int starts = 1;            // distinct multi-start orders improved, best first
  int restarts = 20;         // perturbations in a row without a new best before stopping
  int max_neighbours = 6;    // neighbours tried per step, best ranked first; 0 = all
  int kick_candidates = 1;   // double bridges drawn per perturbation, the surrogate's best kept
  int batch = 2;             // first batch of neighbours solved before a decision (then 2x, 4x, 8x)
  double min_improvement = 1e-6;  // relative energy decrease that counts as better
  double time_limit_s = 20.0;     // the improvement stage, wall clock; 0 = none
  InitialGuess guess = InitialGuess::Surrogate;
  bool dual_warm_start = true;    // with the warm guess, the duals too (fewer Ipopt iterations)
  std::uint64_t seed = 20261214;  // perturbations
  int jobs = 0;                   // worker processes; 0 = number of cores
  FixedOrderOptions solve;        // per NLP; its samples apply to the final result

  void validate(const Instance& instance) const;  // throws InputError naming the option
  nlohmann::json to_json() const;
  int resolved_jobs() const;
  SurrogateOptions surrogate_options() const;  // the surrogate's, with the solve's min_phase_duration
  int resolved_surrogate_pool(int waypoints) const;
  int resolved_surrogate_budget(int waypoints) const;
};

// The initial point of `order`'s transcription with the surrogate's phase durations
// (the spline guess with its own durations if the surrogate finds none).
std::vector<double> surrogate_initial_point(const Instance& instance, const std::vector<int>& order,
                                            const FixedOrderOptions& options, const SurrogateOptions& surrogate);

// Improves the orders of a multi-start result (run_multistart). Returns a result with
// method "multistart+ls": the best order found (never worse than the multi-start's), its
// trajectory, and in its extra fields everything of the multi-start's plus
// "paper_faithful" {energy, order, nlp_solves, wall_time_s}, "improvements" [{time_s,
// energy, order, move}], "local_search" (counts, stop reason, options),
// "surrogate_evaluations". `deadline` (monotonic_seconds, 0 = none) bounds the stage
// besides options.time_limit_s. nlp_solves and wall_time_s cover both stages.
Result improve_multistart(const Instance& instance, const Result& multistart, const LocalSearchOptions& options,
                          const ProgressSink& progress = {}, double deadline = 0.0);

}  // namespace multigoal
