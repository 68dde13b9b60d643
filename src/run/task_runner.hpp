#pragma once
// The loop every search runs over its WorkerPool: keep tasks in flight, hand each
// outcome to the caller (who may submit more), and on a stop (interrupt, deadline, or
// the caller's own) hand out nothing more, drop what is queued, let the running tasks
// finish for a grace time and kill the rest. One runner drives a pool; a pool that
// lives across several runs (the local search's batches) keeps one runner for them.

#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "base/search_outcome.hpp"
#include "base/task_failure.hpp"
#include "run/worker_pool.hpp"

namespace multigoal {

// A run ends in the searches' vocabulary (search_outcome.hpp): complete (nothing left to
// run), interrupted (the stop token, or the caller's stop as an interrupt) or time_limit
// (the deadline passed, or the caller's stop as a time limit).

struct RunLimits {
  static constexpr double kNoLimit = -1.0;
  double deadline = 0.0;                   // monotonic_seconds; 0 = none
  const StopToken* stop = nullptr;         // the run's stop token (must outlive the run); nullptr:
                                           // only the deadline and the caller stop it
  double grace_s = kNoLimit;               // after the deadline: how long running tasks may still
                                           // finish (their budgets apply regardless); negative = no limit
  double interrupt_grace_s = kNoLimit;     // the same after an interrupt
  int max_in_flight = 0;                   // refill while fewer tasks are outstanding; 0 = no limit
  double poll_s = 0.25;                    // longest wait between two calls of `tick`
};

struct RunHooks {
  // Submits one more task (TaskRunner::submit); false when it has none to give now.
  std::function<bool()> refill;
  // Every finished task of this runner, once; may submit more.
  std::function<void(WorkerPool::Outcome&)> on_outcome;
  // When the run stops handing out tasks (not when it simply finishes), and once more
  // with Interrupted if an interrupt comes while it drains after the deadline.
  std::function<void(SearchOutcome)> on_stop;
  // After every wait, with or without an outcome: progress lines and the like.
  std::function<void()> tick;
};

struct RunReport {
  SearchOutcome end = SearchOutcome::Complete;
  int cancelled = 0;                           // queued tasks dropped on stopping
  std::vector<WorkerPool::Outcome> killed;     // outstanding when the grace time ran out (killed: failed)
};

// A worker task's budget (WorkerPool::submit): a backstop against a hung solve, never the
// search's own limit, so each limit gets a grace for the solve to notice it and reply.
// The lesser of the solve's time limit (0 = none) and the time left until `deadline`
// (monotonic_seconds; 0 = none), each plus the grace; 0 when neither is set.
constexpr double kTaskGrace_s = 2.0;
double task_budget_s(double solve_time_limit_s, double deadline);

// A task whose worker died, overran its budget or sent a reply that could not be read:
// the search goes on without it, and says so (on stderr at once, and in its result).

class TaskRunner {
 public:
  explicit TaskRunner(WorkerPool& pool) : pool_(pool) {}

  // Queues a task (also from a hook) and returns its ticket.
  int submit(nlohmann::json task, double budget_s);
  // From a hook: stop as `why` (Interrupted or TimeLimit) says, its grace applying, once
  // the hook returns.
  void stop(SearchOutcome why);
  // Runs until nothing this runner submitted is outstanding, or a stop has been drained.
  // Outcomes of tasks abandoned by an earlier run are dropped.
  RunReport run(const RunLimits& limits, const RunHooks& hooks);

  int outstanding() const { return static_cast<int>(outstanding_.size()); }
  // Every failed task handed to on_outcome so far, over all runs (not those the runner
  // itself killed when a stop's grace ran out: RunReport::killed).
  const std::vector<TaskFailure>& failures() const { return failures_; }
  int workers() const { return pool_.workers(); }

 private:
  WorkerPool& pool_;
  std::set<int> outstanding_;  // submitted, not yet handed to on_outcome
  SearchOutcome stop_ = SearchOutcome::Complete;
  std::vector<TaskFailure> failures_;
};

}  // namespace multigoal
