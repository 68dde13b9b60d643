#include "heuristic/local_search_options.hpp"

#include <algorithm>

#include "run/worker_pool.hpp"  // resolve_jobs

namespace multigoal {

const char* to_string(NeighbourRanking ranking) {
  switch (ranking) {
    case NeighbourRanking::Surrogate: return "surrogate";
    case NeighbourRanking::Turning: return "turning";
    case NeighbourRanking::Length: return "length";
    case NeighbourRanking::Enumeration: return "enumeration";
  }
  return "unknown";
}

const char* to_string(InitialGuess guess) {
  switch (guess) {
    case InitialGuess::Surrogate: return "surrogate";
    case InitialGuess::Warm: return "warm";
    case InitialGuess::Spline: return "spline";
  }
  return "unknown";
}

const OptionTable<LocalSearchOptions>& local_search_option_table() {
  using namespace option_range;
  using O = LocalSearchOptions;
  using R = NeighbourRanking;
  using G = InitialGuess;
  static const OptionTable<O> table =
      OptionTable<O>()
          .nested(&O::neighbourhoods, neighbourhood_option_table(), "")
          .choice("ranking", "--ls-ranking", &O::ranking,
                  {{to_string(R::Surrogate), R::Surrogate},
                   {to_string(R::Length), R::Length},
                   {to_string(R::Turning), R::Turning},
                   {to_string(R::Enumeration), R::Enumeration}},
                  "Neighbour ranking")
          .number("surrogate_pool", "--ls-surrogate-pool", &O::surrogate_pool, closed(1, 100000),
                  "Neighbours per step estimated by the surrogate, shortest paths first", "1100 / N within [20, 60]")
          .number("ranking_tolerance", "--ls-ranking-tolerance", &O::ranking_tolerance, open_closed(0, 0.01),
                  "Relative tolerance on the energy of the surrogate estimates that rank neighbours (NLopt ftol_rel)")
          .number("surrogate_prescreen", "--ls-surrogate-prescreen", &O::surrogate_prescreen, closed(1, 100000),
                  "In the surrogate-only searches: shortest-path neighbours per step scored by the windowed "
                  "estimate of their surrogate (the phases around the hops a move changes); the best "
                  "--ls-surrogate-pool are estimated in full, none whose windowed estimate is 0.2% above the "
                  "current order's (at most --ls-surrogate-pool: no prescreen, the pool shortest, all estimated)",
                  "150 from 40 waypoints, none below")
          .number("window_cache_from", "--ls-window-cache-from", &O::window_cache_from, closed(1, 100000000),
                  "From this many waypoints, with the prescreen: the windowed estimates reuse the windows optimised "
                  "under earlier steps' orders, a neighbour so scored within 1% of the current energy scored "
                  "again without them (above the instance's size: every window of every step optimised)")
          .number("surrogate_searches", "--ls-surrogate-searches", &O::surrogate_searches, closed(0, 64),
                  "Surrogate-only iterated local searches before the NLP perturbations (0: none)")
          .number("surrogate_budget", "--ls-surrogate-budget", &O::surrogate_budget, closed(1, 100000000),
                  "Most surrogate evaluations per such search (each ends first after --ls-surrogate-restarts kicks "
                  "in a row without a gain, or at its share of the time left, half or 0.8 with the prescreen, unless "
                  "--ls-max-solves is given: a search the share ends makes the outcome time_limit)",
                  "max(360000 / N^2, 60 N) within [100, 20000]")
          .number("surrogate_restarts", "--ls-surrogate-restarts", &O::surrogate_restarts, closed(1, 1000000),
                  "Kicks in a row without a gain that end a surrogate-only search",
                  "--ls-restarts; 5x with the prescreen, and past 100 waypoints 5x (N + 100) / 200")
          .number("surrogate_search_tolerance", "--ls-surrogate-search-tolerance", &O::surrogate_search_tolerance,
                  closed(0, 0.01),
                  "Relative tolerance on the energy of a surrogate-only search's full estimates (NLopt ftol_rel)",
                  "1e-7 with the prescreen, 1e-10 without")
          .number("starts", "--ls-starts", &O::starts, closed(1, 1000), "Distinct multi-start orders improved, best first")
          .number("restarts", "--ls-restarts", &O::restarts, closed(0, 1000000),
                  "NLP perturbations in a row without a new best before stopping (a quarter of them, at least one, "
                  "where the surrogate searches prescreen)")
          .number("max_solves", "--ls-max-solves", &O::max_solves, closed(0, 100000000),
                  "NLP solves the search may start; then it ends with the outcome solve_limit. Unlike the "
                  "clock, the same on a loaded machine: with it the surrogate-only searches have no deadline "
                  "of their own either (0: no such budget)")
          .number("max_neighbours", "--ls-max-neighbours", &O::max_neighbours, closed(1, 100000000),
                  "Neighbours tried per step, best ranked first", "all")
          .flag("screen", "--ls-screen,!--ls-no-screen", &O::screen,
                "Solve only neighbours whose surrogate estimate is below (1 + --ls-screen-margin) x the current "
                "order's (default), or every ranked neighbour up to --ls-max-neighbours")
          .number("screen_margin", "--ls-screen-margin", &O::screen_margin, closed(0, 10),
                  "Relative margin of the screen over the current order's estimate")
          .number("batch", "--ls-batch", &O::batch, closed(1, 64),
                  "Neighbours solved before the first decision of a step (then 2x, 4x, 8x); not tied to --jobs")
          .number("kick_candidates", "--ls-kick-candidates", &O::kick_candidates, closed(1, 10000),
                  "Random double bridges drawn per perturbation; the surrogate's best is kept (surrogate ranking)")
          .number("min_improvement", "--ls-min-improvement", &O::min_improvement, closed_open(0, 0.5),
                  "Relative energy decrease that counts as better")
          .number("time_per_waypoint_s", "--improve-time-per-waypoint", &O::time_per_waypoint_s, closed(0, 3600),
                  "Raises --improve-time to this many seconds per waypoint where that is more (0: not raised)")
          .number("time_limit_s", "--improve-time", &O::time_limit_s, at_least(0),
                  "Wall-clock limit for the local search [s]", "none")
          .choice("guess", "--ls-guess", &O::guess,
                  {{to_string(G::Surrogate), G::Surrogate}, {to_string(G::Warm), G::Warm},
                   {to_string(G::Spline), G::Spline}},
                  "Initial guess of each NLP: surrogate (its durations), warm (the current solution), spline")
          .flag("dual_warm_start", "--ls-dual-warm-start,!--ls-primal-warm-start", &O::dual_warm_start,
                "With --ls-guess warm: primal and dual point (default), or the primal point only")
          .number("seed", "", &O::seed, any(), "Random seed of the perturbations")
          .number("jobs", "", &O::jobs, closed(1, 256), "Worker processes", "number of cores")
          .nested(&O::solve, fixed_order_option_table(), "solve", FlagFilter::none());
  return table;
}

void LocalSearchOptions::validate(const Instance& instance) const {
  local_search_option_table().validate(*this);
  neighbourhoods.validate();
  solve.validate(instance);
  surrogate_options().validate(instance);
}

int LocalSearchOptions::resolved_surrogate_budget(int waypoints) const {
  if (surrogate_budget > 0) return surrogate_budget;
  // A cap: the search ends by its own rule first (restarts kicks without a gain) on the
  // instances measured. 360000 / N^2 was sized when an estimate cost about N^2 (SLSQP) and
  // still rules up to 18 waypoints; past them 60 N, since the searches at 60-100 waypoints
  // found far better orders than the NLP's own descents when let run to their rule.
  const int n = std::max(waypoints, 1);
  return std::clamp(std::max(360000 / (n * n), 60 * n), 100, 20000);
}

double LocalSearchOptions::resolved_time_limit(int waypoints) const {
  if (time_limit_s <= 0) return 0.0;
  return std::max(time_limit_s, time_per_waypoint_s * waypoints);
}

int LocalSearchOptions::resolved_surrogate_pool(int waypoints) const {
  if (surrogate_pool > 0) return surrogate_pool;
  return std::clamp(1100 / std::max(waypoints, 1), 20, 60);
}

int LocalSearchOptions::resolved_surrogate_prescreen(int waypoints) const {
  if (surrogate_prescreen > 0) return surrogate_prescreen;
  // The pool of shortest paths is 60 of about 1600 moves at 18 waypoints and 20 of about
  // 20000 at 60: the more it leaves out, the more a better ranking of them finds.
  return waypoints >= 40 ? 150 : 0;
}

bool LocalSearchOptions::surrogate_prescreens(int waypoints) const {
  return resolved_surrogate_prescreen(waypoints) > resolved_surrogate_pool(waypoints);
}

bool LocalSearchOptions::window_cache(int waypoints) const {
  return surrogate_prescreens(waypoints) && waypoints >= window_cache_from;
}

// Where the surrogate searches screen by the windowed estimate a kick of theirs costs a
// fraction of an NLP perturbation, and they find what those would: in ten-minute runs at
// 100 and 200 waypoints, 347 and 70 NLP perturbations after them found nothing, while 100
// kicks of patience instead of 20 in the surrogate searches found lower orders at 60-200
// waypoints (docs/heuristic.md, Order improvement). The patience moves there.
int LocalSearchOptions::resolved_restarts(int waypoints) const {
  if (!surrogate_prescreens(waypoints) || restarts == 0 || surrogate_searches == 0 ||
      ranking != NeighbourRanking::Surrogate)
    return restarts;
  return std::max(1, restarts / 4);
}

int LocalSearchOptions::resolved_surrogate_restarts(int waypoints) const {
  if (surrogate_restarts > 0) return surrogate_restarts;
  if (!surrogate_prescreens(waypoints)) return restarts;
  if (restarts > 1000000 / 5) return restarts;
  // Past 100 waypoints a search with the same seed and more patience goes on where the
  // shorter one stopped, so it ends no higher, and the steps there are cheap enough that
  // it still ends by its own rule (docs/heuristic.md, Order improvement).
  return static_cast<int>(std::min<long long>(1000000, 5LL * restarts * std::max(waypoints + 100, 200) / 200));
}

SurrogateOptions LocalSearchOptions::surrogate_search_options(int waypoints) const {
  SurrogateOptions o = surrogate_options();
  if (surrogate_search_tolerance > 0) o.relative_tolerance = surrogate_search_tolerance;
  else if (surrogate_prescreens(waypoints)) o.relative_tolerance = 1e-7;
  return o;
}

SurrogateOptions LocalSearchOptions::surrogate_options() const {
  SurrogateOptions o;
  o.min_phase_duration = solve.min_phase_duration;
  return o;
}

SurrogateOptions LocalSearchOptions::ranking_surrogate_options() const {
  SurrogateOptions o = surrogate_options();
  o.relative_tolerance = ranking_tolerance;
  return o;
}

nlohmann::json LocalSearchOptions::to_json() const {
  nlohmann::json j = local_search_option_table().to_json(*this);
  j["jobs"] = resolve_jobs(jobs);
  return j;
}

}  // namespace multigoal
