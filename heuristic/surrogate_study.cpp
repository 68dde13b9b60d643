#include "heuristic/surrogate_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "base/median.hpp"
#include "heuristic/candidate_orders.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

namespace {

// Time a worker may overrun its NLP time limit before it is killed.

double factorial(std::size_t n) {
  double f = 1.0;
  for (std::size_t k = 2; k <= n; ++k) f *= static_cast<double>(k);
  return f;
}

// A uniform random permutation (Fisher-Yates) of the instance's ids.
std::vector<int> random_order(const Instance& instance, SplitMix64& rng) {
  std::vector<int> order;
  for (const Waypoint& w : instance.waypoints) order.push_back(w.id);
  for (std::size_t i = order.size(); i-- > 1;) {
    const std::size_t j = std::min(static_cast<std::size_t>(rng.uniform() * (i + 1)), i);
    std::swap(order[i], order[j]);
  }
  return order;
}

// The rows' orders: first up to half the candidates, best turning angle first, then
// distinct random permutations until there are `count`.
std::vector<StudyRow> draw_orders(const Instance& instance, int count, std::uint64_t seed) {
  CandidateOptions candidate_options;
  candidate_options.seed = seed;
  const std::vector<CandidateOrder> candidates = generate_candidate_orders(instance, candidate_options);
  std::vector<StudyRow> rows;
  std::set<std::vector<int>> seen;
  const int from_candidates = std::min<int>((count + 1) / 2, static_cast<int>(candidates.size()));
  for (int i = 0; i < from_candidates; ++i) {
    StudyRow row;
    row.order = candidates[i].order;
    row.source = "candidate";
    row.candidate_rank = i + 1;
    rows.push_back(std::move(row));
    seen.insert(candidates[i].order);
  }
  // Its own stream, so that the random orders do not follow the candidates' draws.
  SplitMix64 rng(seed ^ 0x5eed0f5a77a11ULL);
  while (static_cast<int>(rows.size()) < count) {
    std::vector<int> order = random_order(instance, rng);
    if (!seen.insert(order).second) continue;
    StudyRow row;
    row.order = std::move(order);
    row.source = "random";
    rows.push_back(std::move(row));
  }
  return rows;
}


nlohmann::json study_nlp_to_json(const StudyNlp& nlp) {
  nlohmann::json j = {{"status", to_string(nlp.status)}, {"energy", finite_or_null(nlp.energy)}};
  if (nlp.replied) {
    j["iterations"] = nlp.iterations;
    j["wall_time_s"] = nlp.wall_time_s;
  }
  if (!nlp.replied && nlp.status == Status::NumericalFailure) j["failure"] = nlp.failure;  // the worker died or overran
  return j;
}

}  // namespace

const OptionTable<SurrogateStudyOptions>& surrogate_study_option_table() {
  using namespace option_range;
  using O = SurrogateStudyOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("orders", "--study", &O::orders, closed(2, 100000),
                  "Rank study: N orders (half the multi-start's best candidates, half random), each by the "
                  "surrogate and by the NLP",
                  "no study")
          .number("seed", "--seed", &O::seed, any(), "Seed of the study's orders")
          .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Worker processes for the study's NLPs",
                  "number of cores")
          .nested(&O::surrogate, surrogate_option_table(), "surrogate",
                  FlagFilter::only({"min_phase_duration", "quadrature_points", "max_evaluations"}))
          .nested(&O::nlp, fixed_order_option_table(), "nlp", FlagFilter::only({"segments", "time_limit_s"}));
  return table;
}

void SurrogateStudyOptions::validate(const Instance& instance) const {
  const auto& table = surrogate_study_option_table();
  table.validate(*this);
  if (orders == 0) throw InputError(table.spec("orders").display_name() + ": a study needs at least 2 orders, got 0");
  const double permutations = factorial(instance.waypoints.size());
  if (orders > permutations)
    throw InputError(table.spec("orders").display_name() + ": " + std::to_string(orders) +
                     " orders asked, but the instance has only " +
                     std::to_string(static_cast<long long>(permutations)) + " orders");
  surrogate.validate(instance);
  nlp.validate(instance);
}

bool StudyNlp::has_energy() const { return has_solution(status) && std::isfinite(energy); }

bool StudyRow::surrogate_has_energy() const { return has_solution(surrogate.status) && std::isfinite(surrogate.energy); }

int SurrogateStudyResult::candidate_orders() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const StudyRow& r) { return r.source == "candidate"; }));
}

SurrogateStudyResult run_surrogate_study(const Instance& instance, const SurrogateStudyOptions& options,
                                         const ProgressSink& progress, const StopToken& stop) {
  options.validate(instance);
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  SurrogateStudyResult result;
  result.instance = instance.name;
  result.options = options;
  result.options.nlp.samples = 2;  // only the energy travels back
  result.rows = draw_orders(instance, options.orders, options.seed);
  std::vector<StudyRow>& rows = result.rows;
  const int n = static_cast<int>(rows.size());

  // The pool is forked before any solver runs in this process.
  const FixedOrderOptions nlp_options = result.options.nlp;
  auto handler = [&instance, nlp_options, stop](const nlohmann::json& task) {
    return solve_reply_to_json(run_solve_task(instance, nlp_options, solve_task_from_json(task), stop));
  };

  const double budget = task_budget_s(nlp_options.nlp.time_limit_s, 0.0);
  WorkerPool pool(std::min(resolve_jobs(options.jobs), n), handler);
  TaskRunner runner(pool);
  std::vector<int> tickets;
  for (const StudyRow& row : rows) {
    SolveTask task;  // the study keeps energies only: no final point
    task.order = row.order;
    task.final_x_if_at_most = -std::numeric_limits<double>::infinity();
    tickets.push_back(runner.submit(solve_task_to_json(task), budget));
  }

  // The surrogate runs here while the workers solve.
  for (StudyRow& row : rows) row.surrogate = estimate_energy(instance, row.order, options.surrogate);
  say("surrogate done for " + std::to_string(n) + " orders");

  std::vector<bool> answered(n, false);
  int done = 0;
  // An interrupt drops the queue; the running solves see it too and end soon.
  RunLimits limits;
  limits.stop = &stop;
  limits.poll_s = 0.5;
  RunHooks hooks;
  hooks.on_outcome = [&](WorkerPool::Outcome& o) {
    const int index = static_cast<int>(std::find(tickets.begin(), tickets.end(), o.ticket) - tickets.begin());
    ++done;
    answered[index] = true;
    StudyNlp& nlp = rows[index].nlp;
    if (o.ok) {
      const SolveReply reply = solve_reply_from_json(o.reply, instance);
      nlp.status = reply.result.status;
      nlp.energy = has_solution(reply.result.status) ? reply.result.energy : std::numeric_limits<double>::quiet_NaN();
      nlp.replied = true;
      nlp.iterations = reply.result.solver.iterations;
      nlp.wall_time_s = reply.result.wall_time_s;
    } else {
      nlp.status = Status::NumericalFailure;
      nlp.energy = std::numeric_limits<double>::quiet_NaN();
      nlp.failure = o.failure;
    }
    char line[160];
    std::snprintf(line, sizeof line, "NLP %d/%d done (%.2f s)", done, n, o.wall_time_s);
    say(line);
  };
  runner.run(limits, hooks);

  // Pairs with both energies, overall and per source.
  std::vector<double> surrogate_all, nlp_all, surrogate_candidate, nlp_candidate, surrogate_random, nlp_random;
  std::vector<double> surrogate_times, nlp_times, ratios;
  for (int i = 0; i < n; ++i) {
    StudyRow& row = rows[i];
    if (!answered[i]) {
      row.nlp.status = stop.stop_requested() ? Status::Interrupted : Status::NotRun;
      row.nlp.energy = std::numeric_limits<double>::quiet_NaN();
    }
    surrogate_times.push_back(row.surrogate.wall_time_s);
    if (row.nlp.replied) nlp_times.push_back(row.nlp.wall_time_s);
    const bool nlp_ok = row.nlp.has_energy(), surrogate_ok = row.surrogate_has_energy();
    result.nlp_failures += !nlp_ok;
    result.surrogate_failures += !surrogate_ok;
    if (!nlp_ok || !surrogate_ok) continue;
    const double estimate = row.surrogate.energy, actual = row.nlp.energy;
    surrogate_all.push_back(estimate);
    nlp_all.push_back(actual);
    ratios.push_back(estimate / actual);
    result.surrogate_below_nlp += estimate < actual;
    const bool candidate = row.source == "candidate";
    (candidate ? surrogate_candidate : surrogate_random).push_back(estimate);
    (candidate ? nlp_candidate : nlp_random).push_back(actual);
  }
  result.pairs = static_cast<int>(surrogate_all.size());
  // Fewer than three orders of one source say little about its ranking.
  if (surrogate_all.size() >= 2) result.all = rank_agreement(surrogate_all, nlp_all);
  if (surrogate_candidate.size() >= 3) result.candidates = rank_agreement(surrogate_candidate, nlp_candidate);
  if (surrogate_random.size() >= 3) result.random = rank_agreement(surrogate_random, nlp_random);
  if (result.all) result.median_surrogate_over_nlp = median(ratios);
  result.median_surrogate_time_s = median(surrogate_times);
  result.median_nlp_time_s = median(nlp_times);
  return result;
}

nlohmann::json surrogate_estimate_to_json(const SurrogateEstimate& e) {
  return {{"status", to_string(e.status)},
          {"energy", finite_or_null(e.energy)},
          {"passage_times", e.passage_times},
          {"durations", e.durations},
          {"uniform_energy", finite_or_null(e.uniform_energy)},
          {"evaluations", e.evaluations},
          {"wall_time_s", e.wall_time_s},
          {"nlopt_result", e.nlopt_result}};
}

nlohmann::json rank_agreement_to_json(const RankAgreement& a) {
  nlohmann::json top = nlohmann::json::object();
  for (std::size_t i = 0; i < a.top_k_sizes.size(); ++i)
    top[std::to_string(a.top_k_sizes[i])] = static_cast<bool>(a.best_in_top_k[i]);
  return {{"items", a.items},
          {"spearman", a.spearman},
          {"kendall_tau", a.kendall_tau},
          {"pairs_ordered_correctly", a.pairs_ordered_correctly},
          {"nlp_best_in_surrogate_top_k", top}};
}

nlohmann::json surrogate_study_to_json(const SurrogateStudyResult& result) {
  nlohmann::json agreement = nlohmann::json::object();
  if (result.all) agreement["all"] = rank_agreement_to_json(*result.all);
  if (result.candidates) agreement["candidates"] = rank_agreement_to_json(*result.candidates);
  if (result.random) agreement["random"] = rank_agreement_to_json(*result.random);
  nlohmann::json pairs = nlohmann::json::array();
  for (const StudyRow& row : result.rows)
    pairs.push_back({{"order", row.order},
                     {"source", row.source},
                     {"candidate_rank", row.candidate_rank},
                     {"surrogate", surrogate_estimate_to_json(row.surrogate)},
                     {"nlp", study_nlp_to_json(row.nlp)}});
  return {{"instance", result.instance},
          {"method", "surrogate-study"},
          {"seed", result.options.seed},
          {"surrogate_options", result.options.surrogate.to_json()},
          {"nlp_options", result.options.nlp.to_json()},
          {"agreement", agreement},
          {"surrogate_below_nlp", result.surrogate_below_nlp},
          {"median_surrogate_over_nlp", finite_or_null(result.median_surrogate_over_nlp)},
          {"median_surrogate_time_s", result.median_surrogate_time_s},
          {"median_nlp_time_s", finite_or_null(result.median_nlp_time_s)},
          {"pairs", pairs}};
}

}  // namespace multigoal
