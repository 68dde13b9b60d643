#pragma once
// The options of the order local search (local_search.hpp) and its two choices, the
// neighbour ranking and the initial guess of each NLP.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "heuristic/order_moves.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"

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

// Where the NLP of a neighbour starts.
enum class InitialGuess {
  Surrogate,  // the spline guess with the surrogate's optimised durations: ~6 Ipopt
              // iterations per neighbour of the best LAT-18 and LIN-18B orders
  Warm,       // the current solution, mapped (warm_start.hpp): ~44
  Spline      // the transcription's own guess (minimum-jerk durations): ~55
};
const char* to_string(InitialGuess guess);

struct LocalSearchOptions {
  NeighbourhoodOptions neighbourhoods;
  NeighbourRanking ranking = NeighbourRanking::Surrogate;
  // Neighbours estimated by the surrogate per step (Surrogate ranking); 0: 1100 / N
  // within [20, 60], since an estimate costs more with more waypoints (docs/heuristic.md).
  int surrogate_pool = 0;
  // NLopt's relative tolerance on the energy for those ranking estimates. They only order
  // neighbours and screen them by a margin of screen_margin, so a looser tolerance than
  // the surrogate's own does the job in fewer evaluations (docs/numerics.md, Speed). The
  // surrogate-only searches compare estimates by min_improvement and have their own
  // (surrogate_search_tolerance).
  double ranking_tolerance = 1e-6;
  // In the surrogate-only searches, the pool is the best of this many shortest-path
  // neighbours by the windowed estimate of their surrogate (windowed_surrogate.hpp), and
  // none is estimated in full whose windowed estimate is not below the current order's
  // (by a margin); at most the pool: no prescreen, the pool shortest, all estimated (0:
  // 150 from 40 waypoints, none below). From 60 waypoints it found lower orders on most
  // instances measured (docs/heuristic.md, Order improvement).
  int surrogate_prescreen = 0;
  // From this many waypoints, with the prescreen: windows optimised under one step's base
  // are kept and reused by the next steps' windowed estimates (window_cache.hpp), and a
  // neighbour so scored within 1% of the current energy is scored again without them.
  // Faster searches, with the same or lower orders where the clock binds; below 100,
  // where the searches end by their own rule in seconds anyway, the changed scores led
  // them to higher orders more often than to lower ones (docs/heuristic.md, Order
  // improvement).
  int window_cache_from = 100;
  // Surrogate-only iterated local searches run from the starts' best order (Surrogate
  // ranking; 0: none), each until surrogate_restarts kicks in a row bring no gain, their
  // share of the time left has passed (half, 0.8 with the prescreen; not under
  // max_solves), or this many full surrogate estimates are spent
  // (0: max(360000 / N^2, 60 N) within [100, 20000]: 1111 at 18 waypoints, 6000 at 100);
  // the orders they end at are solved and improved by NLP.
  int surrogate_searches = 2;
  int surrogate_budget = 0;
  // Kicks in a row without a gain that end a surrogate-only search (0: `restarts`, five
  // times as many where the prescreen is on, and past 100 waypoints 5 (N + 100) / 200
  // times: 150 kicks at 200 waypoints by default).
  int surrogate_restarts = 0;
  // NLopt's relative tolerance on the energy of a surrogate-only search's full estimates
  // (0: 1e-7 where the prescreen is on, the surrogate's own 1e-10 below). The searches
  // compare estimates by min_improvement (1e-6), and a tighter tolerance only spends
  // L-BFGS iterations on digits no comparison reads (docs/heuristic.md, Order
  // improvement).
  double surrogate_search_tolerance = 0.0;
  int starts = 1;            // distinct multi-start orders improved, best first
  // NLP perturbations in a row without a new best before stopping; a quarter of them (at
  // least one) where the surrogate searches prescreen (resolved_restarts).
  int restarts = 20;
  int max_solves = 0;        // NLP solves the search may start; 0 = no such budget
  int max_neighbours = 6;    // neighbours tried per step, best ranked first; 0 = all
  // With the surrogate ranking, a neighbour is solved only when its estimate is below
  // (1 + screen_margin) times the current order's: a step at a local optimum then solves
  // few or none instead of max_neighbours. Measured on eleven 18-waypoint instances, 404
  // of 412 moves the NLP accepted had an estimate below the current one and all within
  // +4% (docs/heuristic.md, Order improvement).
  bool screen = true;
  double screen_margin = 0.05;
  int kick_candidates = 1;   // double bridges drawn per perturbation, the surrogate's best kept
  int batch = 2;             // first batch of neighbours solved before a decision (then 2x, 4x, 8x)
  double min_improvement = 1e-6;  // relative energy decrease that counts as better
  double time_limit_s = 20.0;     // the improvement stage, wall clock; 0 = none
  // ... raised to this many seconds per waypoint where that is more (0: not raised): an
  // NLP and a neighbourhood cost more with more waypoints, and a fixed 20 s let the
  // search do next to nothing at 100 waypoints.
  double time_per_waypoint_s = 0.5;
  // The limit for an instance of `waypoints` (0 = none).
  double resolved_time_limit(int waypoints) const;
  InitialGuess guess = InitialGuess::Surrogate;
  bool dual_warm_start = true;    // with the warm guess, the duals too (fewer Ipopt iterations)
  std::uint64_t seed = 20261214;  // perturbations
  int jobs = 0;                   // worker processes; 0 = number of cores
  FixedOrderOptions solve;        // per NLP; its samples apply to the final result

  void validate(const Instance& instance) const;  // throws InputError naming the option
  nlohmann::json to_json() const;                 // jobs as resolved (resolve_jobs)
  SurrogateOptions surrogate_options() const;  // the surrogate's, with the solve's min_phase_duration
  SurrogateOptions ranking_surrogate_options() const;  // the same with ranking_tolerance
  SurrogateOptions surrogate_search_options(int waypoints) const;  // with the resolved surrogate_search_tolerance
  int resolved_surrogate_pool(int waypoints) const;
  int resolved_surrogate_prescreen(int waypoints) const;
  int resolved_surrogate_budget(int waypoints) const;
  int resolved_surrogate_restarts(int waypoints) const;
  int resolved_restarts(int waypoints) const;  // of the NLP perturbations
  bool surrogate_prescreens(int waypoints) const;  // the prescreen is above the pool
  bool window_cache(int waypoints) const;          // prescreens and window_cache_from is reached
};

// Its own options with the neighbourhoods beside them. Seed, jobs and solve have no flags:
// the heuristic (heuristic_run.hpp) gives the local search the multi-start's.
const OptionTable<LocalSearchOptions>& local_search_option_table();

}  // namespace multigoal
