// Running a baseline: the ordering step, then the fixed-order optimiser on its order (in
// this process), or on many orders (random, exhaustive) in worker processes.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <thread>

#include "base/median.hpp"
#include "base/number_format.hpp"
#include "baselines/order_baselines.hpp"
#include "heuristic/candidate_orders.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/solve_task.hpp"

namespace multigoal {

using nlohmann::json;

namespace {

constexpr int kMaxCount = 10000;
constexpr int kBestOrdersKept = 10;

bool is_reference(const std::string& method) { return method.rfind("reference:", 0) == 0; }

// ---------------------------------------------------------------------------------------
// Many orders, each solved by solve_fixed_order in a worker process.
//
// Replies are small (status, energy, iterations, solve time). A worker also sends the
// full result when its energy is at most the best energy the parent knew when it
// submitted the order: the final best (lowest energy, ties to the earlier order) is at
// most every energy known at any time, so its full result always arrives, while only
// the few orders that improved on the best so far ship a trajectory. Orders are
// submitted a few at a time so that this threshold stays current and the time limit
// stops submissions promptly.

struct Record {
  Status status = Status::NotRun;
  double energy = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;
  double solve_time_s = 0.0;
  std::string failure;
  bool evaluated = false;  // a definite outcome: solved, or failed for a reason of its own
};

struct Batch {
  std::vector<Record> records;
  int best = -1;
  std::optional<SolveReply> best_reply;  // the best order's, when it brought its final point
  int evaluated = 0, solved = 0, failed = 0, solves_run = 0;
  bool interrupted = false;
  std::vector<TaskFailure> task_failures;  // tasks lost to a worker's death or budget
};

Batch solve_batch(const Instance& instance, const std::vector<std::vector<int>>& orders,
                  const BaselineOptions& options, double deadline, const BaselineProgress& progress,
                  const std::string& label, const StopToken& stop) {
  const double began = monotonic_seconds();
  const int total = static_cast<int>(orders.size());
  const int workers = std::max(1, std::min(resolve_jobs(options.jobs), total));
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };

  const FixedOrderOptions solve_options = options.solve;
  auto handler = [&instance, solve_options, stop](const json& task) {
    return solve_reply_to_json(run_solve_task(instance, solve_options, solve_task_from_json(task), stop));
  };
  const double budget = task_budget_s(options.solve.nlp.time_limit_s, deadline);

  Batch b;
  b.records.resize(total);
  std::vector<int> index_of_ticket;
  int submitted = 0;
  const bool line_per_solve = total <= 100;
  bool final_line = false;
  double last_line = began;
  char line[1024];
  // "<label>: 12/40320 solved or failed (0 failed)[, <last>], best so far E (order ...),
  // 3.1 s elapsed, about 9000 s left"; `prefix` says why the run stopped, `last` what
  // the order just finished gave.
  auto report = [&](const std::string& prefix, const std::string& last) {
    const double elapsed = monotonic_seconds() - began;
    std::string best = "none yet";
    if (b.best >= 0) {
      best = format_number(b.records[b.best].energy);
      if (!line_per_solve) best += " (order " + format_order(orders[b.best]) + ")";
      else best += " (" + std::string(label == "random" ? "draw " : "order ") + std::to_string(b.best + 1) + ")";
    }
    std::string left;
    if (b.evaluated > 0 && b.evaluated < total && !final_line) {
      std::snprintf(line, sizeof line, ", about %.0f s left", elapsed / b.evaluated * (total - b.evaluated));
      left = line;
    }
    std::snprintf(line, sizeof line, "%s%s: %d/%d solved or failed (%d failed)%s, best so far %s, %.1f s elapsed%s",
                  prefix.c_str(), label.c_str(), b.evaluated, total, b.failed, last.c_str(), best.c_str(), elapsed,
                  left.c_str());
    say(line);
    last_line = monotonic_seconds();
  };

  {
    WorkerPool pool(workers, handler);
    TaskRunner runner(pool);
    // At the deadline the queue is dropped and the running solves end by themselves (they
    // have the deadline); an interrupt kills them at once.
    RunLimits limits;
    limits.stop = &stop;
    limits.deadline = deadline;
    limits.interrupt_grace_s = 0.0;
    limits.max_in_flight = 2 * workers;
    RunHooks hooks;
    hooks.refill = [&] {
      if (submitted == total) return false;
      // Only an order that may be the best brings its final point.
      SolveTask task;
      task.order = orders[submitted];
      task.deadline = deadline;
      if (b.best >= 0) task.final_x_if_at_most = b.records[b.best].energy;
      const int ticket = runner.submit(solve_task_to_json(task), budget);
      if (ticket >= static_cast<int>(index_of_ticket.size())) index_of_ticket.resize(ticket + 1, -1);
      index_of_ticket[ticket] = submitted++;
      return true;
    };
    hooks.on_stop = [&](SearchOutcome why) {
      if (why == SearchOutcome::Interrupted) b.interrupted = true;
    };
    hooks.on_outcome = [&](WorkerPool::Outcome& o) {
      const int index = index_of_ticket.at(o.ticket);
      Record& r = b.records[index];
      const bool cut_by_deadline = deadline > 0 && monotonic_seconds() >= deadline;
      if (!o.ok) {
        ++b.solves_run;
        r.failure = o.failure;
        if (cut_by_deadline) {
          r.status = Status::TimeLimit;
        } else {
          r.status = Status::NumericalFailure;
          r.evaluated = true;
        }
      } else if (o.reply.contains("skipped")) {
        r.status = Status::TimeLimit;
        r.failure = o.reply["skipped"].get<std::string>();
      } else {
        SolveReply reply = solve_reply_from_json(o.reply, instance);
        b.solves_run += reply.result.nlp_solves;  // refinement passes included
        r.status = reply.result.status;
        r.iterations = reply.result.solver.iterations;
        r.solve_time_s = reply.result.wall_time_s;
        if (has_solution(r.status)) {
          r.energy = reply.result.energy;
          r.evaluated = true;
          // ranks_before, and among equals the earlier order.
          const auto& held = b.best < 0 ? r : b.records[b.best];
          const bool better = b.best < 0 || ranks_before(r.status, r.energy, held.status, held.energy) ||
                              (!ranks_before(held.status, held.energy, r.status, r.energy) && index < b.best);
          if (better) {
            b.best = index;
            b.best_reply.reset();
            if (!reply.final_x.empty()) b.best_reply = std::move(reply);
          }
        } else if (r.status == Status::Interrupted || (r.status == Status::TimeLimit && cut_by_deadline)) {
          // stopped from outside: not this order's own outcome
        } else {
          r.evaluated = true;
        }
      }
      if (r.evaluated) {
        ++b.evaluated;
        if (has_solution(r.status)) ++b.solved;
        else ++b.failed;
      }
      if (line_per_solve) {
        const std::string what = has_solution(r.status) ? " " + format_number(r.energy)
                                 : r.failure.empty()       ? std::string()
                                                           : ": " + r.failure;
        std::snprintf(line, sizeof line, ", %s %d %s%s (%.2f s)", label == "random" ? "draw" : "order", index + 1,
                      to_string(r.status), what.c_str(), o.wall_time_s);
        report("", line);
      }
    };
    hooks.tick = [&] {
      if (!line_per_solve && monotonic_seconds() - last_line >= options.progress_interval_s) report("", "");
    };
    runner.run(limits, hooks);
    b.task_failures = runner.failures();
  }
  if (!line_per_solve || b.evaluated < total) {
    final_line = true;
    report(b.interrupted                 ? "stopped by an interrupt: "
           : b.evaluated < total         ? "stopped by the time limit: "
                                         : "finished: ",
           "");
  }
  return b;
}

// The batch as a Result: the best order's solve when every order has its outcome;
// otherwise (time limit, interrupt) status time_limit or interrupted with the best order
// found so far, and its energy in the record's best_found.
Result batch_result(const Instance& instance, const std::vector<std::vector<int>>& orders, Batch& b,
                    const BaselineOptions& options, const BaselineProgress& progress, const StopToken& stop,
                    OrderBatchRecord& record) {
  const int total = static_cast<int>(orders.size());
  const bool complete = b.evaluated == total;
  Result r;
  std::optional<Result> best_result;
  if (b.best >= 0 && b.best_reply) best_result = keep_solution(instance, options.solve, std::move(*b.best_reply));
  if (b.best >= 0 && !best_result && complete) {
    // Not expected (see solve_batch); re-solving in this process is safe now that the
    // pool is gone.
    if (progress) progress("re-solving the best order to obtain its trajectory");
    const Result again = solve_fixed_order(instance, orders[b.best], options.solve, stop);
    b.solves_run += again.nlp_solves;
    if (has_solution(again.status)) best_result = again;
  }
  if (complete && b.best >= 0 && best_result) {
    r = std::move(*best_result);
  } else if (complete) {
    const int shown = b.best >= 0 ? b.best : 0;
    r = unsolved_result(instance, orders[shown], b.best >= 0 ? Status::NumericalFailure : b.records[0].status);
  } else {
    r = unsolved_result(instance, b.best >= 0 ? orders[b.best] : orders[0],
                        b.interrupted || stop.stop_requested() ? Status::Interrupted : Status::TimeLimit);
  }
  r.instance = instance;
  r.nlp_solves = b.solves_run;
  r.search = complete ? SearchOutcome::Complete
             : b.interrupted || stop.stop_requested() ? SearchOutcome::Interrupted
                                                              : SearchOutcome::TimeLimit;

  std::vector<int> solved;
  for (int i = 0; i < total; ++i)
    if (has_solution(b.records[i].status)) solved.push_back(i);
  std::sort(solved.begin(), solved.end(), [&](int x, int y) {
    if (b.records[x].energy != b.records[y].energy) return b.records[x].energy < b.records[y].energy;
    return x < y;
  });
  record.total = total;
  record.evaluated = b.evaluated;
  record.solved = b.solved;
  record.failed = b.failed;
  record.task_failures = b.task_failures;
  for (int k = 0; k < std::min<int>(kBestOrdersKept, static_cast<int>(solved.size())); ++k)
    record.best_orders.push_back({orders[solved[k]], b.records[solved[k]].energy, b.records[solved[k]].status});
  record.cut_short = !complete;
  if (!complete && b.best >= 0) record.best_found = OrderEnergy{orders[b.best], b.records[b.best].energy, b.records[b.best].status};

  if (options.method == "random") {
    // The floor: what the fixed-order optimiser gives on orders chosen with no regard to
    // the geometry. An ordering method should beat the median comfortably and the best
    // of the draws at least; failed draws count as worse than the worst.
    RandomFloor floor;
    std::vector<double> energies;
    for (int i = 0; i < total; ++i) {
      const Record& rec = b.records[i];
      floor.draws.push_back({i + 1, orders[i], rec.status, rec.energy, rec.iterations, rec.solve_time_s, rec.failure});
      if (has_solution(rec.status)) energies.push_back(rec.energy);
    }
    floor.seed = options.seed;
    floor.count = total;
    floor.solved = b.solved;
    floor.failed = b.failed;
    const double none = std::nan("");
    floor.best = energies.empty() ? none : *std::min_element(energies.begin(), energies.end());
    floor.median = energies.empty() ? none : median(energies);
    floor.worst = energies.empty() ? none : *std::max_element(energies.begin(), energies.end());
    record.random = std::move(floor);
  }
  return r;
}

}  // namespace

const std::vector<std::string>& baseline_method_names() {
  static const std::vector<std::string> names = {"shortest-path", "min-turn", "nearest",
                                                 "reference:NAME", "random", "exhaustive"};
  return names;
}

const OptionTable<BaselineOptions>& baseline_option_table() {
  using namespace option_range;
  using O = BaselineOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .text("method", "--method", &O::method,
                "shortest-path (Held-Karp, <= 20 waypoints), min-turn (least total turning angle), nearest, "
                "reference:NAME (an order stored in the instance), random (--count seeded orders: a floor), "
                "exhaustive (every order, <= 8 waypoints)")
          .number("seed", "--seed", &O::seed, any(), "Random seed (random)")
          .number("count", "--count", &O::count, closed(1, kMaxCount), "Random orders drawn and solved (random)")
          .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Worker processes for random and exhaustive",
                  "number of cores")
          .number("time_limit_s", "--time-limit", &O::time_limit_s, at_least(0), "Wall-clock limit for the whole run [s]",
                  "none")
          .number("memory_limit_mib", "--memory-limit", &O::memory_limit_mib, closed(1, 1048576),
                  "Memory for the min-turn table [MiB]")
          .number("progress_interval_s", "--progress-interval", &O::progress_interval_s, above(0),
                  "Seconds between progress lines (exhaustive)")
          .nested(&O::solve, fixed_order_option_table(), "solve", FlagFilter::except({"time_limit_s"}));
  return table;
}

void BaselineOptions::validate(const Instance& instance) const {
  const bool known = method == "shortest-path" || method == "min-turn" || method == "nearest" ||
                     method == "random" || method == "exhaustive" || is_reference(method);
  if (!known) {
    std::string valid;
    for (const auto& m : baseline_method_names()) valid += (valid.empty() ? "" : ", ") + m;
    throw InputError("method: unknown method '" + method + "' (valid: " + valid + ")");
  }
  if (is_reference(method)) {
    const std::string name = method.substr(std::string("reference:").size());
    if (!instance.reference_orders.count(name)) {
      std::string known_names;
      for (const auto& [k, v] : instance.reference_orders) known_names += (known_names.empty() ? "" : ", ") + k;
      throw InputError("method: instance '" + instance.name + "' has no reference order '" + name +
                       "' (it has: " + (known_names.empty() ? "none" : known_names) + ")");
    }
  }
  baseline_option_table().validate(*this);
  solve.validate(instance);
  if (method == "shortest-path") check_shortest_path_fits(instance);
  if (method == "min-turn") check_min_turn_fits(instance, memory_limit_bytes());
  if (method == "exhaustive") check_exhaustive_fits(instance);
}

json BaselineOptions::to_json() const {
  json j = baseline_option_table().to_json(*this);
  j["jobs"] = resolve_jobs(jobs);
  return j;
}

Result run_baseline(const Instance& instance, const BaselineOptions& options, const BaselineProgress& progress,
                    const StopToken& stop) {
  const double began = monotonic_seconds();
  options.validate(instance);
  const double deadline = options.time_limit_s > 0 ? began + options.time_limit_s : 0.0;
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const std::string& method = options.method;
  auto info = std::make_shared<BaselineReport>();
  info->method = method;
  Result r;

  if (method == "random" || method == "exhaustive") {
    const std::vector<std::vector<int>> orders =
        method == "random" ? random_orders(instance, options.seed, options.count) : all_orders(instance);
    const double ordering = monotonic_seconds() - began;
    info->ordering_time_s = ordering;
    if (method == "random") {
      info->seed = options.seed;
      info->count = options.count;
    }
    say(method + ": " + std::to_string(orders.size()) + " orders to solve on " +
        std::to_string(std::min<int>(resolve_jobs(options.jobs), static_cast<int>(orders.size()))) + " worker processes");
    Batch batch = solve_batch(instance, orders, options, deadline, progress, method, stop);
    r = batch_result(instance, orders, batch, options, progress, stop, info->batch.emplace());
  } else {
    std::vector<int> order;
    if (method == "shortest-path") {
      order = shortest_path_order(instance);
      info->objective = "path_length";
      info->objective_value = path_length(instance, order);
    } else if (method == "min-turn") {
      info->table_bytes = min_turn_memory_estimate(static_cast<int>(instance.waypoints.size()));
      order = min_turn_order(instance, options.memory_limit_bytes());
      info->objective = "turning_angle";
      info->objective_value = total_turning_angle(instance, order);
    } else if (method == "nearest") {
      order = nearest_neighbour_order(instance);
    } else {
      order = instance.reference_orders.at(method.substr(std::string("reference:").size()));
    }
    const double ordering = monotonic_seconds() - began;
    info->ordering_time_s = ordering;
    char line[256];
    std::snprintf(line, sizeof line, "%s: order found in %.3f s; solving it", method.c_str(), ordering);
    say(std::string(line) + ": " + format_order(order));

    FixedOrderOptions o = options.solve;
    bool out_of_time = false;
    if (deadline > 0) {
      const double left = deadline - monotonic_seconds();
      if (left <= 0) out_of_time = true;
      else o.nlp.time_limit_s = o.nlp.time_limit_s > 0 ? std::min(o.nlp.time_limit_s, left) : left;
    }
    if (stop.stop_requested()) r = unsolved_result(instance, order, Status::Interrupted);
    else if (out_of_time) r = unsolved_result(instance, order, Status::TimeLimit);
    else r = solve_fixed_order(instance, order, o, stop);
  }

  info->path_length = path_length(instance, r.order);
  info->turning_angle = total_turning_angle(instance, r.order);
  r.instance = instance;
  r.method = "baseline:" + method;
  r.wall_time_s = monotonic_seconds() - began;
  info->params = options.to_json();
  r.report = std::move(info);
  return r;
}

}  // namespace multigoal
