#include "heuristic/local_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <thread>

#include "collocation/transcription.hpp"
#include "collocation/warm_start.hpp"
#include "heuristic/candidate_orders.hpp"
#include "heuristic/local_search_worker.hpp"
#include "heuristic/neighbours_by_length.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

namespace {

constexpr double kProgressEvery_s = 3.0;
using nlohmann::json;
using Order = std::vector<int>;

// A solved order: its energy, Ipopt's primal-dual point of the first (uniform) pass (with
// the warm guess only: it is the next warm start's base; empty otherwise), the
// primal point of the last pass (on the refined mesh of result.solver.mesh.segments) and the
// worker's result (with two trajectory samples: solve_task.hpp).
struct Solution {
  Order order;
  double energy = 0.0;
  NlpPoint point;
  std::vector<double> final_x;
  Result result;
};

class Search {
 public:
  Search(const Instance& instance, const LocalSearchOptions& options, const ProgressSink& progress, double deadline,
         double began, double incumbent, const StopToken& stop)
      : instance_(instance),
        path_length_(instance),
        all_moves_(enumerate_moves(static_cast<int>(instance.waypoints.size()), options.neighbourhoods)),
        options_(options),
        progress_(progress),
        stop_(stop),
        deadline_(deadline),
        began_(began),
        best_energy_(incumbent),
        rng_(options.seed),
        pool_(resolve_jobs(options.jobs), local_search_worker(instance, options, stop)),
        runner_(pool_),
        last_report_(began) {}

  // The multi-start's starts, then perturbations of the best while they pay off.
  std::optional<Solution> run(const std::vector<Order>& starts) {
    std::optional<Solution> best;
    for (std::size_t i = 0; i < starts.size() && !should_stop(); ++i) {
      stage_ = "start " + std::to_string(i + 1);
      std::optional<Solution> s = solve_one(starts[i], nullptr);
      if (!s) continue;
      s = descend(std::move(*s));
      if (!best || s->energy < best->energy) best = std::move(s);
    }
    const int n = static_cast<int>(instance_.waypoints.size());
    if (best && n >= 3 && options_.ranking == NeighbourRanking::Surrogate && options_.surrogate_searches > 0 &&
        !should_stop())
      best = from_surrogate_searches(std::move(*best));
    int in_a_row = 0;
    const int restarts = options_.resolved_restarts(n);
    while (best && n >= 3 && in_a_row < restarts && !should_stop()) {
      ++perturbations_;
      stage_ = "perturbation " + std::to_string(perturbations_);
      OrderMove kick;
      Order kicked;
      if (!draw_kick(best->order, kick, kicked)) {
        ++in_a_row;  // every kick drawn was solved before: nothing new to learn
        continue;
      }
      std::optional<Solution> s = solve_one(kicked, &*best);
      if (!s) {
        ++in_a_row;
        continue;
      }
      note_if_best(*s, kick.describe());
      s = descend(std::move(*s));
      if (s->energy < best->energy * (1.0 - options_.min_improvement)) {
        best = std::move(s);
        in_a_row = 0;
      } else {
        ++in_a_row;
      }
    }
    // A surrogate search its share of the time cut short makes the answer depend on the
    // machine's speed as much as the search's own limit does.
    outcome_ = stop_.stop_requested()                 ? SearchOutcome::Interrupted
               : out_of_time() || surrogate_out_of_time_ ? SearchOutcome::TimeLimit
               : out_of_solves()                      ? SearchOutcome::SolveLimit
                                                      : SearchOutcome::Complete;
    if (outcome_ == SearchOutcome::TimeLimit && !out_of_time())
      stop_reason_ = "time_limit: the surrogate searches' share of the time ran out";
    else if (outcome_ != SearchOutcome::Complete) stop_reason_ = to_string(outcome_);
    else stop_reason_ = best ? "local optimum and " + std::to_string(restarts) + " perturbations without improvement"
                             : "no start solved";
    return best;
  }

  SearchOutcome outcome() const { return outcome_; }

  LocalSearchStats statistics() const {
    LocalSearchStats st;
    st.nlp_solves = nlp_solves_;
    st.orders_solved = static_cast<int>(cache_.size());
    st.steps = steps_;
    st.local_optima = local_optima_;
    st.perturbations = perturbations_;
    st.stop_reason = stop_reason_;
    st.surrogate_evaluations = surrogate_evaluations_;
    st.surrogate_time_s = surrogate_time_s_;
    st.accepted_ranks = accepted_ranks_;
    st.surrogate_search_orders = surrogate_search_orders_;
    st.screened_out = screened_out_;
    st.surrogate_guesses = surrogate_guesses();
    st.surrogate_pool = options_.resolved_surrogate_pool(static_cast<int>(instance_.waypoints.size()));
    st.wall_time_s = monotonic_seconds() - began_;
    st.task_failures = runner_.failures();
    return st;
  }
  int nlp_solves() const { return nlp_solves_; }
  int surrogate_evaluations() const { return surrogate_evaluations_ + surrogate_guesses(); }
  const std::vector<Improvement>& improvements() const { return improvements_; }

 private:
  bool out_of_time() const { return deadline_ > 0 && monotonic_seconds() >= deadline_; }
  bool out_of_solves() const { return options_.max_solves > 0 && started_solves_ >= options_.max_solves; }
  // With the surrogate guess every NLP solve starts from one surrogate estimate.
  int surrogate_guesses() const { return options_.guess == InitialGuess::Surrogate ? nlp_solves_ : 0; }
  bool should_stop() const { return out_of_time() || out_of_solves() || stop_.stop_requested(); }

  // surrogate_searches surrogate-only searches from best's order, in the workers (a fixed
  // number, with seeds from the run's stream, so the outcome does not depend on --jobs);
  // the orders they end at are solved cold, descended from by NLP, and the best kept.
  Solution from_surrogate_searches(Solution best) {
    stage_ = "surrogate search";
    const int budget = options_.resolved_surrogate_budget(static_cast<int>(best.order.size()));
    // At most half the time left, so that the NLP's descents from what they find have the
    // other; where they prescreen, 0.8 of it, as the NLP's part after them is then short
    // (resolved_restarts). Under a budget of NLP solves only the search's own limit, as a
    // deadline of their own would make the answer depend on the machine's load.
    const double now = monotonic_seconds();
    const double share = options_.surrogate_prescreens(static_cast<int>(best.order.size())) ? 0.8 : 0.5;
    const double surrogate_deadline = options_.max_solves > 0 ? deadline_
                                      : deadline_ > 0       ? now + share * std::max(0.0, deadline_ - now)
                                                            : 0.0;
    std::map<int, int> search_of_ticket;
    for (int k = 0; k < options_.surrogate_searches; ++k) {
      const json task = {{"surrogate_search", {{"start", best.order}, {"budget", budget}, {"seed", rng_.next()}}},
                         {"deadline", surrogate_deadline}};
      search_of_ticket[runner_.submit(task, budget_s())] = k;
    }
    const double began = monotonic_seconds();
    std::vector<Order> found(options_.surrogate_searches);
    // The searches have the deadline themselves; an interrupt abandons them.
    RunLimits limits = batch_limits();
    limits.deadline = 0.0;
    RunHooks hooks;
    hooks.on_outcome = [&](WorkerPool::Outcome& o) {
      if (!o.ok) return;  // a dead worker: that search found nothing
      found[search_of_ticket.at(o.ticket)] = o.reply.at("order").get<Order>();
      surrogate_evaluations_ += o.reply.value("evaluations", 0);
      surrogate_out_of_time_ = surrogate_out_of_time_ || o.reply.value("out_of_time", false);
    };
    runner_.run(limits, hooks);
    surrogate_time_s_ += monotonic_seconds() - began;
    std::set<Order> tried;
    for (const Order& order : found) {
      if (order.empty() || cache_.count(order) || !tried.insert(order).second || should_stop()) continue;
      ++surrogate_search_orders_;
      std::optional<Solution> s = solve_one(order, nullptr);
      if (!s) continue;
      note_if_best(*s, "surrogate search");
      s = descend(std::move(*s));
      if (s->energy < best.energy * (1.0 - options_.min_improvement)) best = std::move(*s);
    }
    return best;
  }

  // A random double bridge of `order` giving an order not solved before: with the
  // surrogate ranking the best by the surrogate of kick_candidates such draws (a blind
  // kick mostly lands far uphill). False when none of the draws was new.
  bool draw_kick(const Order& order, OrderMove& kick, Order& kicked) {
    const int n = static_cast<int>(order.size());
    const int wanted = options_.ranking == NeighbourRanking::Surrogate ? options_.kick_candidates : 1;
    std::vector<OrderMove> moves;
    std::vector<Order> orders;
    for (int draw = 0; draw < 4 * wanted && static_cast<int>(orders.size()) < wanted; ++draw) {
      const OrderMove m = random_double_bridge(n, rng_);
      Order next = apply_move(order, m);
      if (cache_.count(next) || std::find(orders.begin(), orders.end(), next) != orders.end()) continue;
      moves.push_back(m);
      orders.push_back(std::move(next));
    }
    if (orders.empty()) return false;
    std::size_t pick = 0;
    if (orders.size() > 1) {
      const std::vector<double> estimates = estimate(orders);
      pick = static_cast<std::size_t>(std::min_element(estimates.begin(), estimates.end()) - estimates.begin());
    }
    kick = moves[pick];
    kicked = std::move(orders[pick]);
    return true;
  }

  // Descends from s to a local optimum of the ranked, truncated neighbourhood.
  Solution descend(Solution s) {
    for (;;) {
      if (should_stop()) return s;
      std::vector<OrderMove> moves;
      const std::vector<Order> neighbours = ranked_neighbours(s.order, moves);
      std::optional<Solution> next = first_better(neighbours, s, &moves);
      if (!next) {
        if (!should_stop()) ++local_optima_;
        return s;
      }
      ++steps_;
      accepted_ranks_.push_back(last_rank_);
      s = std::move(*next);
      note_if_best(s, last_move_, last_rank_);
    }
  }

  // Distinct neighbours of `order` not solved before, cheapest-looking first, at most
  // max_neighbours of them; `moves` receives the move that made each.
  std::vector<Order> ranked_neighbours(const Order& order, std::vector<OrderMove>& moves) {
    struct Candidate {
      Order order;
      OrderMove move;
      double score;
    };
    std::vector<Candidate> all;
    const bool by_length = options_.ranking == NeighbourRanking::Length || options_.ranking == NeighbourRanking::Surrogate;
    const int pool = options_.ranking == NeighbourRanking::Surrogate
                         ? options_.resolved_surrogate_pool(static_cast<int>(order.size()))
                         : 0;
    if (by_length && options_.max_neighbours > 0) {
      // Only the first max(pool, max_neighbours) of the ranking are used below, so only
      // those are built and looked up in the cache. The parent does this while the
      // workers wait.
      const std::size_t wanted = static_cast<std::size_t>(std::max(pool, options_.max_neighbours));
      NeighboursByLength ranked(order, all_moves_, path_length_);
      while (all.size() < wanted) {
        std::optional<NeighboursByLength::Ranked> next = ranked.next();
        if (!next) break;
        if (cache_.count(next->order)) continue;
        all.push_back({std::move(next->order), next->move, next->length});
      }
    } else {
      int index = 0;
      for (Neighbour& c : distinct_neighbours(order, options_.neighbourhoods)) {
        if (cache_.count(c.order)) continue;
        Order& next = c.order;
        double score = index++;
        if (options_.ranking == NeighbourRanking::Turning) score = total_turning_angle(instance_, next);
        if (by_length) score = path_length_(next);
        all.push_back({std::move(next), c.move, score});
      }
      std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
    }
    auto by_score = [](const Candidate& a, const Candidate& b) { return a.score < b.score; };
    if (options_.ranking == NeighbourRanking::Surrogate) {
      // The surrogate agrees with the NLP far better than the path length does
      // (docs/heuristic.md, Order improvement), but costs milliseconds per order: only the
      // shortest surrogate_pool are estimated, and they go first.
      const int estimated = std::min<int>(pool, static_cast<int>(all.size()));
      std::vector<Order> shortest;
      for (int i = 0; i < estimated; ++i) shortest.push_back(all[i].order);
      const std::vector<double> estimates = estimate(shortest);
      for (int i = 0; i < estimated; ++i) all[i].score = estimates[i];
      std::stable_sort(all.begin(), all.begin() + estimated, by_score);
      if (options_.screen) {
        // Those past the pool have no estimate and go too.
        const double limit = estimate({order})[0] * (1.0 + options_.screen_margin);
        int kept = 0;
        while (kept < estimated && all[kept].score < limit) ++kept;
        // Counted: the neighbours max_neighbours would have let through that the screen kept out.
        const int cap = options_.max_neighbours > 0 ? options_.max_neighbours : estimated;
        screened_out_ += std::min(estimated, cap) - std::min(kept, cap);
        all.resize(kept);
      }
    }
    if (options_.max_neighbours > 0 && static_cast<int>(all.size()) > options_.max_neighbours)
      all.resize(options_.max_neighbours);
    std::vector<Order> out;
    moves.clear();
    for (auto& c : all) {
      out.push_back(std::move(c.order));
      moves.push_back(c.move);
    }
    return out;
  }

  // Surrogate energies of `orders` (infinity where it found none), computed in the
  // workers, a contiguous share each, and remembered.
  std::vector<double> estimate(const std::vector<Order>& orders) {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> out(orders.size(), inf);
    std::vector<int> missing;
    for (std::size_t i = 0; i < orders.size(); ++i) {
      auto it = surrogate_cache_.find(orders[i]);
      if (it != surrogate_cache_.end()) out[i] = it->second;
      else missing.push_back(static_cast<int>(i));
    }
    if (missing.empty()) return out;
    const double began = monotonic_seconds();
    const int chunks = std::min<int>(pool_.workers(), static_cast<int>(missing.size()));
    std::map<int, std::vector<int>> chunk_of_ticket;
    for (int c = 0; c < chunks; ++c) {
      std::vector<int> members;
      json list = json::array();
      for (std::size_t k = c * missing.size() / chunks; k < (c + 1) * missing.size() / chunks; ++k) {
        members.push_back(missing[k]);
        list.push_back(orders[missing[k]]);
      }
      chunk_of_ticket[runner_.submit({{"surrogate", list}}, budget_s())] = members;
    }
    // Estimates take milliseconds: they are always waited for.
    RunLimits limits = batch_limits();
    limits.deadline = 0.0;
    limits.stop = nullptr;
    RunHooks hooks;
    hooks.on_outcome = [&](WorkerPool::Outcome& o) {
      if (!o.ok) return;  // a dead worker: its share ranks last, uncached
      const std::vector<int>& members = chunk_of_ticket.at(o.ticket);
      const json& energies = o.reply.at("energies");
      for (std::size_t k = 0; k < members.size(); ++k) {
        const int i = members[k];
        out[i] = energies[k].is_number() ? energies[k].get<double>() : inf;
        surrogate_cache_[orders[i]] = out[i];
      }
      surrogate_evaluations_ += static_cast<int>(members.size());
    };
    runner_.run(limits, hooks);
    surrogate_time_s_ += monotonic_seconds() - began;
    return out;
  }

  // A batch stops at the deadline or on an interrupt and abandons its running solves
  // at once (what has arrived still counts).
  RunLimits batch_limits() const {
    RunLimits limits;
    limits.deadline = deadline_;
    limits.stop = &stop_;
    limits.grace_s = 0.0;
    limits.interrupt_grace_s = 0.0;
    limits.poll_s = 0.5;
    return limits;
  }

  // Solves one order, warm-started from `base` (with the warm guess) or not.
  std::optional<Solution> solve_one(const Order& order, const Solution* base) {
    return first_below({order}, base, std::numeric_limits<double>::infinity(), nullptr);
  }

  // The best order of the first batch of `orders` that has one below base's energy by
  // min_improvement; every order warm-started from base.
  std::optional<Solution> first_better(const std::vector<Order>& orders, const Solution& base,
                                       const std::vector<OrderMove>* moves) {
    return first_below(orders, &base, base.energy * (1.0 - options_.min_improvement), moves);
  }

  // Solves `orders` (from the guess of options.guess; `base` is the current solution
  // the warm guess starts from, nullptr for none) in batches of batch, 2 batch,
  // 4 batch, then 8 batch orders in list order, and returns the lowest energy below
  // `threshold` of the first batch that has one (ties: the earlier). The batches do not
  // depend on the number of workers, and every solve of a batch counts, so the search
  // is the same for any number of workers and no solve is wasted; the batches grow
  // because the best-ranked neighbours are the likely improvements, and a batch ends
  // by waiting for its slowest solve.
  std::optional<Solution> first_below(const std::vector<Order>& orders, const Solution* base, double threshold,
                                      const std::vector<OrderMove>* moves) {
    SolveTask task;
    if (base && options_.guess == InitialGuess::Warm) {
      task.base_order = base->order;
      task.base = base->point;
      task.warm_duals = options_.dual_warm_start;
    }
    // Without a base the warm guess starts where the fixed-order solve does by default.
    if (options_.guess == InitialGuess::Surrogate) task.guess = DurationGuess::Surrogate;
    if (options_.guess == InitialGuess::Spline) task.guess = DurationGuess::Spline;
    // The primal-dual point is what a warm start of a neighbour needs.
    task.want_point = options_.guess == InitialGuess::Warm;
    task.deadline = deadline_;
    const int n = static_cast<int>(orders.size());
    int size = options_.batch;
    for (int begin = 0; begin < n && !should_stop(); begin += size, size = std::min(2 * size, 8 * options_.batch)) {
      int end = std::min(n, begin + size);
      // The last batch under a budget of solves is cut to what is left of it.
      if (options_.max_solves > 0) end = std::min(end, begin + (options_.max_solves - started_solves_));
      std::map<int, int> index_of_ticket;
      for (int i = begin; i < end; ++i) {
        task.order = orders[i];
        index_of_ticket[runner_.submit(solve_task_to_json(task), budget_s())] = i;
        ++started_solves_;
      }
      std::vector<std::optional<WorkerPool::Outcome>> outcomes(end - begin);
      RunHooks hooks;
      hooks.on_outcome = [&](WorkerPool::Outcome& o) {
        if (o.ok && o.reply.contains("result")) ++nlp_solves_;
        outcomes[index_of_ticket.at(o.ticket) - begin] = std::move(o);
      };
      hooks.tick = [&] { report(base ? base->energy : best_energy_); };
      runner_.run(batch_limits(), hooks);
      std::optional<Solution> best;
      int best_index = -1;
      for (int i = begin; i < end; ++i) {
        if (!outcomes[i - begin]) continue;
        std::optional<Solution> s = take(orders[i], *outcomes[i - begin]);
        if (s && s->energy < threshold && (!best || s->energy < best->energy)) {
          best = std::move(s);
          best_index = i;
        }
      }
      if (best) {
        if (moves) last_move_ = (*moves)[best_index].describe();
        last_rank_ = best_index + 1;
        return best;
      }
    }
    return std::nullopt;
  }

  // The solution in an outcome, if any; every finished solve goes into the cache.
  std::optional<Solution> take(const Order& order, const WorkerPool::Outcome& o) {
    if (!o.ok || o.reply.contains("skipped")) return std::nullopt;  // failed or cut: not cached
    SolveReply reply = solve_reply_from_json(o.reply, instance_);
    const Status status = reply.result.status;
    if (status == Status::TimeLimit || status == Status::Interrupted) return std::nullopt;
    // An order whose mesh could not be refined to tolerance has no trustworthy energy to
    // compare: it is not taken, like a failed solve.
    if (!is_accurate(status) || reply.final_x.empty()) {
      cache_[order] = std::numeric_limits<double>::quiet_NaN();
      return std::nullopt;
    }
    Solution s;
    s.order = order;
    s.energy = reply.result.energy;
    if (reply.point) s.point = std::move(*reply.point);
    s.final_x = std::move(reply.final_x);
    s.result = std::move(reply.result);
    cache_[order] = s.energy;
    return s;
  }

  // `rank`: the neighbour's place in its ranked list (0: not from a neighbourhood).
  void note_if_best(const Solution& s, const std::string& move, int rank = 0) {
    if (!(s.energy < best_energy_ * (1.0 - options_.min_improvement))) return;
    best_energy_ = s.energy;
    improvements_.push_back(Improvement{monotonic_seconds() - began_, s.energy, s.order, move, stage_, nlp_solves_,
                                        surrogate_evaluations_, rank});
    char line[256];
    std::snprintf(line, sizeof line, "%.1f s: new best %.6f by %s (%s)", monotonic_seconds() - began_, s.energy,
                  move.c_str(), stage_.c_str());
    say(line);
  }

  void report(double current) {
    const double now = monotonic_seconds();
    if (now - last_report_ < kProgressEvery_s) return;
    last_report_ = now;
    char line[256];
    std::snprintf(line, sizeof line, "%.1f s: %d NLP solves, %zu orders; current %.6f, best %.6f; %s, %d moves",
                  now - began_, nlp_solves_, cache_.size(), current, best_energy_, stage_.c_str(), steps_);
    say(line);
  }

  void say(const std::string& line) const {
    if (progress_) progress_(line);
  }

  double budget_s() const {
    return task_budget_s(options_.solve.nlp.time_limit_s, deadline_);
  }

  const Instance& instance_;
  const PathLength path_length_;
  const std::vector<OrderMove> all_moves_;  // every move on an order of the instance's size
  const LocalSearchOptions& options_;
  const ProgressSink& progress_;
  StopToken stop_;
  double deadline_, began_, best_energy_;
  SplitMix64 rng_;
  WorkerPool pool_;
  TaskRunner runner_;  // every batch runs through it; a stopped batch's stragglers are dropped
  std::map<Order, double> cache_;  // energy of every order solved (NaN: no solution)
  std::map<Order, double> surrogate_cache_;
  int surrogate_evaluations_ = 0;
  double surrogate_time_s_ = 0.0;
  std::vector<Improvement> improvements_;
  std::vector<int> accepted_ranks_;  // place of each accepted neighbour in its ranked list
  std::string stage_, last_move_, stop_reason_;
  SearchOutcome outcome_ = SearchOutcome::Complete;
  int nlp_solves_ = 0, steps_ = 0, local_optima_ = 0, perturbations_ = 0, last_rank_ = 0;
  int started_solves_ = 0;           // NLP solves submitted, counted against max_solves
  bool surrogate_out_of_time_ = false;  // a surrogate search ended at its deadline
  int surrogate_search_orders_ = 0;  // distinct new orders the surrogate searches ended at
  int screened_out_ = 0;             // ranked neighbours not solved because of the screen
  double last_report_;
};

// The best `count` distinct solved orders of a multi-start result, lowest energy first
// (ties: better rank).
std::vector<Order> start_orders(const Result& multistart, int count) {
  struct Candidate {
    double energy;
    int rank;
    Order order;
  };
  std::vector<Candidate> solved;
  if (const auto* report = report_as<MultistartReport>(multistart))
    for (const CandidateRecord& c : report->candidates)
      if (has_solution(c.status) && std::isfinite(c.energy)) solved.push_back({c.energy, c.rank, c.order});
  std::stable_sort(solved.begin(), solved.end(), [](const Candidate& a, const Candidate& b) {
    return a.energy < b.energy || (a.energy == b.energy && a.rank < b.rank);
  });
  std::vector<Order> out;
  std::set<Order> seen;
  for (const auto& c : solved)
    if (static_cast<int>(out.size()) < count && seen.insert(c.order).second) out.push_back(c.order);
  if (out.empty() && has_solution(multistart.status) && !multistart.order.empty()) out.push_back(multistart.order);
  return out;
}

}  // namespace

Result improve_multistart(const Instance& instance, const Result& multistart, const LocalSearchOptions& options,
                          const ProgressSink& progress, double deadline, const StopToken& stop) {
  const double began = monotonic_seconds();
  options.validate(instance);
  const double limit = options.resolved_time_limit(static_cast<int>(instance.waypoints.size()));
  if (limit > 0) deadline = deadline > 0 ? std::min(deadline, began + limit) : began + limit;
  const bool have_start = has_solution(multistart.status);
  const double incumbent = have_start ? multistart.energy : std::numeric_limits<double>::infinity();

  std::optional<Solution> best;
  auto report = std::make_shared<LocalSearchReport>();
  SearchOutcome outcome = SearchOutcome::Interrupted;
  int solves = 0;
  if (!stop.stop_requested()) {
    const std::vector<Order> starts = start_orders(multistart, options.starts);
    char line[128];
    std::snprintf(line, sizeof line, "local search from %zu start(s), %d worker(s)", starts.size(),
                  resolve_jobs(options.jobs));
    if (progress) progress(line);
    Search search(instance, options, progress, deadline, began, incumbent, stop);
    best = search.run(starts);
    report->stats = search.statistics();
    outcome = search.outcome();
    report->improvements = search.improvements();
    solves = search.nlp_solves();
    report->surrogate_evaluations = search.surrogate_evaluations();
  } else {
    report->stats.stop_reason = to_string(SearchOutcome::Interrupted);
  }
  report->stats.options = options.to_json();

  Result result = multistart;
  if (best && (!have_start || best->energy < multistart.energy * (1.0 - options.min_improvement))) {
    // The workers sent a few samples only: the full trajectory is sampled here from the
    // best order's last-pass point, on the mesh that pass solved on.
    result = best->result;
    sample_solution(instance, options.solve, best->final_x, result);
    result.solver.options = options.solve.to_json();
  }
  result.instance = instance;
  result.method = "multistart+ls";
  // The first stage cut short says more than the second: the starts were incomplete.
  const bool first_complete = !multistart.search || *multistart.search == SearchOutcome::Complete;
  result.search = first_complete ? outcome : *multistart.search;
  result.nlp_solves = multistart.nlp_solves + solves;
  result.wall_time_s = multistart.wall_time_s + (monotonic_seconds() - began);
  if (const auto* starts = report_as<MultistartReport>(multistart)) report->starts = *starts;
  report->paper_faithful = {multistart.status, have_start ? multistart.energy : std::nan(""), multistart.order,
                            multistart.nlp_solves, multistart.wall_time_s};
  result.report = std::move(report);
  return result;
}

}  // namespace multigoal
