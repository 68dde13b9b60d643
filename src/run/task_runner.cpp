#include "run/task_runner.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>


namespace multigoal {

int TaskRunner::submit(nlohmann::json task, double budget_s) {
  const int ticket = pool_.submit(std::move(task), budget_s);
  outstanding_.insert(ticket);
  return ticket;
}

void TaskRunner::stop(SearchOutcome why) {
  if (stop_ == SearchOutcome::Complete) stop_ = why;
}

RunReport TaskRunner::run(const RunLimits& limits, const RunHooks& hooks) {
  RunReport report;
  bool draining = false;
  double drain_until = 0.0;  // monotonic_seconds; negative: no limit
  while (true) {
    if (draining && stop_ == SearchOutcome::TimeLimit && limits.stop && limits.stop->stop_requested()) {
      // An interrupt while draining after the deadline: its (shorter) grace applies.
      stop_ = SearchOutcome::Interrupted;
      if (limits.interrupt_grace_s >= 0) {
        const double until = monotonic_seconds() + limits.interrupt_grace_s;
        drain_until = drain_until < 0 ? until : std::min(drain_until, until);
      }
      if (hooks.on_stop) hooks.on_stop(stop_);
    }
    if (!draining) {
      if (stop_ == SearchOutcome::Complete) {
        if (limits.stop && limits.stop->stop_requested()) stop_ = SearchOutcome::Interrupted;
        else if (limits.deadline > 0 && monotonic_seconds() >= limits.deadline) stop_ = SearchOutcome::TimeLimit;
      }
      if (stop_ != SearchOutcome::Complete) {
        draining = true;
        for (int ticket : pool_.queued_tickets()) outstanding_.erase(ticket);
        report.cancelled = pool_.cancel_queued();
        const double grace = stop_ == SearchOutcome::Interrupted ? limits.interrupt_grace_s : limits.grace_s;
        drain_until = grace < 0 ? -1.0 : monotonic_seconds() + grace;
        if (hooks.on_stop) hooks.on_stop(stop_);
      } else if (hooks.refill) {
        while ((limits.max_in_flight <= 0 || outstanding() < limits.max_in_flight) && hooks.refill()) {
        }
      }
    }
    if (outstanding_.empty()) break;
    double wait = limits.poll_s;
    if (draining && drain_until >= 0) {
      const double left = drain_until - monotonic_seconds();
      if (left <= 0) break;
      wait = std::min(wait, left);
    }
    std::optional<WorkerPool::Outcome> o = pool_.wait_any(wait);
    if (o && outstanding_.erase(o->ticket) > 0) {
      if (!o->ok) {
        failures_.push_back({o->ticket, o->failure, {}});
        std::fprintf(stderr, "multigoal: task %d failed: %s; the search goes on without it\n", o->ticket,
                     o->failure.c_str());
      }
      if (hooks.on_outcome) hooks.on_outcome(*o);
    }
    if (hooks.tick) hooks.tick();
  }

  // Past the grace time: what still runs is killed, and reported rather than handed on.
  if (!outstanding_.empty()) {
    for (int ticket : pool_.queued_tickets()) outstanding_.erase(ticket);  // submitted by a hook while draining
    report.cancelled += pool_.cancel_queued();
    pool_.kill_running("still running when the grace time after the run's stop ran out: killed");
    while (std::optional<WorkerPool::Outcome> o = pool_.wait_any(0.0))
      if (outstanding_.erase(o->ticket) > 0) report.killed.push_back(std::move(*o));
    outstanding_.clear();
  }
  report.end = stop_;
  stop_ = SearchOutcome::Complete;  // the next run starts afresh
  return report;
}

double task_budget_s(double solve_time_limit_s, double deadline) {
  double budget = solve_time_limit_s > 0 ? solve_time_limit_s + kTaskGrace_s : 0.0;
  if (deadline > 0) {
    const double left = std::max(0.0, deadline - monotonic_seconds()) + kTaskGrace_s;
    budget = budget > 0 ? std::min(budget, left) : left;
  }
  return budget;
}

}  // namespace multigoal
