#pragma once
// Beyond the paper: improvement of the multi-start's orders by local search over visit
// orders (docs/heuristic.md, Order improvement). Every neighbour (order_moves.hpp) is solved by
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
//   `restarts` perturbations in a row found nothing better (a quarter of them where the
//   surrogate searches prescreen: resolved_restarts), or the time limit.
// - A cache of every order solved: none is solved twice.
// A time limit or SIGINT ends the search with the best order so far; only they make a
// run depend on the machine.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "heuristic/local_search_options.hpp"
#include "heuristic/local_search_report.hpp"
#include "heuristic/multistart.hpp"  // ProgressSink
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

// Improves the orders of a multi-start result (run_multistart). Returns a result with
// method "multistart+ls": the best order found (never worse than the multi-start's), its
// trajectory, and a LocalSearchReport: the multi-start's report, its answer before the
// search (paper_faithful), every improvement, the search's counts and how it ended.
// `deadline` (monotonic_seconds, 0 = none) bounds the stage
// besides options.time_limit_s. nlp_solves and wall_time_s cover both stages.
Result improve_multistart(const Instance& instance, const Result& multistart, const LocalSearchOptions& options,
                          const ProgressSink& progress = {}, double deadline = 0.0,
                          const StopToken& stop = StopToken::signals());

}  // namespace multigoal
