#include "heuristic/multistart.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>

#include "base/number_format.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

const OptionTable<MultistartOptions>& multistart_option_table() {
  using namespace option_range;
  using O = MultistartOptions;
  static const OptionTable<O> table = OptionTable<O>()
      .nested(&O::candidates, candidate_option_table(), "")
      .number("nlp_top", "--nlp-top", &O::nlp_top, closed(1, 100000), "Candidates solved, smallest turning angle first")
      .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Worker processes", "number of cores")
      .number("time_limit_s", "--time-limit", &O::time_limit_s, at_least(0), "Wall-clock limit for the whole run [s]",
              "none")
      .nested(&O::solve, fixed_order_option_table(), "solve", FlagFilter::except({"time_limit_s"}));
  return table;
}

void MultistartOptions::validate(const Instance& instance) const {
  multistart_option_table().validate(*this);
  candidates.validate();
  solve.validate(instance);
}

nlohmann::json MultistartOptions::to_json() const {
  nlohmann::json j = multistart_option_table().to_json(*this);
  j["jobs"] = resolve_jobs(jobs);
  return j;
}

Result run_multistart(const Instance& instance, const MultistartOptions& options, const ProgressSink& progress,
                      const StopToken& stop) {
  const double began = monotonic_seconds();
  options.validate(instance);
  const double deadline = options.time_limit_s > 0 ? began + options.time_limit_s : 0.0;
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };

  CandidateSummary summary;
  const std::vector<CandidateOrder> candidates = generate_candidate_orders(instance, options.candidates, &summary);
  const int K = std::min<int>(options.nlp_top, static_cast<int>(candidates.size()));
  char line[512];
  std::snprintf(line, sizeof line, "candidates: %d segments, %d orders generated, %d distinct; solving the best %d",
                summary.segments_found, summary.orders_generated, summary.distinct_orders, K);
  say(line);

  // Each worker solves one order; the run's deadline travels with the task (the
  // monotonic clock is shared by the processes) so a solve started late gets less time.
  const FixedOrderOptions solve_options = options.solve;
  auto handler = [&instance, solve_options, stop](const nlohmann::json& task) {
    return solve_reply_to_json(run_solve_task(instance, solve_options, solve_task_from_json(task), stop));
  };

  // Any candidate may be the one kept: every reply brings its final point.
  std::vector<nlohmann::json> tasks;
  for (int i = 0; i < K; ++i) {
    SolveTask task;
    task.order = candidates[i].order;
    task.deadline = deadline;
    tasks.push_back(solve_task_to_json(task));
  }
  const double budget = task_budget_s(options.solve.nlp.time_limit_s, deadline);

  std::vector<WorkerPool::Outcome> outcomes;
  std::vector<TaskFailure> task_failures;
  {
    WorkerPool pool(std::min(resolve_jobs(options.jobs), std::max(K, 1)), handler);
    TaskRunner runner(pool);
    std::vector<int> tickets;
    for (const auto& t : tasks) tickets.push_back(runner.submit(t, budget));
    outcomes.resize(K);
    int done = 0;
    double best = std::numeric_limits<double>::infinity();
    // No deadline here: a task started past it skips itself, and says so. An interrupt
    // drops the queue; the running solves see it too and end soon.
    RunLimits limits;
    limits.stop = &stop;
    limits.poll_s = 0.5;
    RunHooks hooks;
    hooks.on_outcome = [&](WorkerPool::Outcome& o) {
      const int index = static_cast<int>(std::find(tickets.begin(), tickets.end(), o.ticket) - tickets.begin());
      ++done;
      std::string what;
      if (!o.ok) {
        what = "failed: " + o.failure;
      } else if (o.reply.contains("skipped")) {
        what = "skipped: time limit";
      } else {
        const nlohmann::json& r = o.reply.at("result");
        const std::string status = r.value("status", "");
        const double e = r["energy"].is_number() ? r["energy"].get<double>() : NAN;
        if (has_solution(status_from_string(status)) && e < best) best = e;
        std::snprintf(line, sizeof line, "%s %.6f", status.c_str(), e);
        what = line;
      }
      std::snprintf(line, sizeof line, "NLP %d/%d done: rank %d %s (%.2f s); best so far %s", done, K, index + 1,
                    what.c_str(), o.wall_time_s, std::isfinite(best) ? format_fixed(best).c_str() : "none");
      say(line);
      outcomes[index] = std::move(o);
    };
    runner.run(limits, hooks);
    task_failures = runner.failures();
  }

  // Lowest energy among the solved candidates; ties go to the better rank, so the
  // answer does not depend on which worker finished first.
  Result best;
  std::vector<double> best_x;  // its last pass's point, to sample its trajectory from
  int best_rank = -1;
  auto report = std::make_shared<MultistartReport>();
  int solves = 0;
  int cut_short = 0;  // candidates the run's deadline or an interrupt left unsolved
  int infeasible = 0, unsolved = 0;  // candidates the NLP found infeasible / without a solution
  for (int i = 0; i < K; ++i) {
    auto& o = outcomes[i];
    CandidateRecord c;
    c.rank = i + 1;
    c.order = candidates[i].order;
    c.turning_angle = candidates[i].turning_angle;
    c.energy = c.solve_time_s = std::nan("");
    if (o.ticket < 0) {
      ++cut_short;
      c.status = stop.stop_requested() ? Status::Interrupted : Status::NotRun;
    } else if (!o.ok) {
      c.status = Status::NumericalFailure;
      c.failure = o.failure;
    } else if (o.reply.contains("skipped")) {
      ++cut_short;
      c.status = Status::TimeLimit;
      c.failure = o.reply["skipped"].get<std::string>();
    } else {
      SolveReply reply = solve_reply_from_json(o.reply, instance);
      std::vector<double> final_x = std::move(reply.final_x);
      Result r = std::move(reply.result);
      solves += r.nlp_solves;
      if (r.status == Status::TimeLimit || r.status == Status::Interrupted) ++cut_short;
      c.status = r.status;
      if (r.status == Status::Infeasible) ++infeasible;
      if (!has_solution(r.status)) ++unsolved;
      c.energy = has_solution(r.status) ? r.energy : std::nan("");
      c.iterations = r.solver.iterations;
      c.inertia_corrections = r.solver.inertia_corrections;
      c.nlp_solves = r.nlp_solves;
      // The energy on the first (uniform) mesh, before refinement: how the candidates would
      // have ranked without it (docs/numerics.md, Mesh refinement).
      if (r.solver.mesh && !r.solver.mesh->passes.empty()) {
        c.first_pass_energy = r.solver.mesh->passes[0].energy;
        c.mesh_passes = static_cast<int>(r.solver.mesh->passes.size());
      }
      c.solve_time_s = r.wall_time_s;
      if (has_solution(r.status) && (best_rank < 0 || ranks_before(r.status, r.energy, best.status, best.energy))) {
        best = std::move(r);
        best_x = std::move(final_x);
        best_rank = i + 1;
      } else if (best_rank < 0 && i == 0) {
        best = std::move(r);  // keeps the first-ranked failure's status if nothing solves
      }
    }
    report->candidates.push_back(std::move(c));
  }

  Result result = best;
  if (best_rank > 0) {
    sample_solution(instance, options.solve, best_x, result);
    result.solver.options = options.solve.to_json();
  }
  result.instance = instance;
  result.method = "multistart";
  result.search = stop.stop_requested() ? SearchOutcome::Interrupted
                  : cut_short > 0             ? SearchOutcome::TimeLimit
                                              : SearchOutcome::Complete;
  if (best_rank < 0) {
    if (outcomes.empty() || outcomes[0].ticket < 0 || !outcomes[0].ok || outcomes[0].reply.contains("skipped"))
      result.status = stop.stop_requested() ? Status::Interrupted
                      : deadline > 0 && monotonic_seconds() >= deadline ? Status::TimeLimit
                                                                      : Status::NumericalFailure;
    result.energy = std::numeric_limits<double>::quiet_NaN();
    result.trajectory = {};
    result.passage_times.clear();
    if (result.order.empty() && !candidates.empty()) result.order = candidates[0].order;
  }
  result.nlp_solves = solves;
  result.wall_time_s = monotonic_seconds() - began;
  report->params = options.to_json();
  report->task_failures = task_failures;
  report->seed = options.candidates.seed;
  report->best_rank = best_rank;
  report->summary = {summary, K, infeasible, unsolved};
  result.report = std::move(report);
  return result;
}

}  // namespace multigoal
