#pragma once
// NLP solves in child processes. Ipopt with MUMPS is not thread-safe on this platform,
// so parallel solves need processes; a process also contains a crash or a runaway
// solve. Tasks and replies are JSON messages over pipes. The pool is created before
// any solver runs (fork of a single-threaded parent) and the handler runs in the
// children, which inherit everything the parent had when the pool was made.

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/types.h>

namespace multigoal {

// Worker processes for a `jobs` option: jobs itself when > 0; 0 means one per core.
int resolve_jobs(int jobs);

class WorkerPool {
 public:
  using Handler = std::function<nlohmann::json(const nlohmann::json& task)>;

  struct Outcome {
    int ticket = -1;
    bool ok = false;             // false: the worker died or overran its budget
    nlohmann::json reply;        // the handler's answer when ok
    std::string failure;         // why not ok
    double wall_time_s = 0.0;    // from dispatch to reply
  };

  // Starts `workers` >= 1 child processes, each running `handler` on the tasks it gets.
  WorkerPool(int workers, Handler handler);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues a task; returns its ticket. A task still running `budget_s` seconds after it
  // was dispatched (0 = no budget) is killed and reported as failed.
  int submit(nlohmann::json task, double budget_s);
  // One finished task, waiting at most `timeout_s` (negative: as long as it takes
  // while work is queued or running). Nothing when the timeout passed or no work is left.
  std::optional<Outcome> wait_any(double timeout_s);
  // Drops queued tasks that no worker has started; returns how many.
  int cancel_queued();
  // The tickets of the queued tasks, oldest first.
  std::vector<int> queued_tickets() const;
  // Kills the workers of the running tasks (replacing them); each task's outcome is
  // failed with `why` and comes out of wait_any.
  void kill_running(const std::string& why);

  int workers() const { return static_cast<int>(workers_.size()); }
  int running() const;
  int queued() const { return static_cast<int>(queue_.size()); }

  // Runs every task and returns the outcomes in task order; on_done sees each as it ends.
  std::vector<Outcome> run_all(const std::vector<nlohmann::json>& tasks, double budget_s,
                               const std::function<void(const Outcome&)>& on_done = {});

 private:
  struct Worker {
    pid_t pid = -1;
    int to_child = -1, from_child = -1;
    int ticket = -1;           // running task, or -1 when idle
    double started = 0.0, budget = 0.0;
  };
  struct Pending {
    int ticket;
    nlohmann::json task;
    double budget;
  };

  void spawn(Worker& w);
  void retire(Worker& w, const std::string& why, std::vector<Outcome>& done);
  void dispatch();

  Handler handler_;
  std::vector<Worker> workers_;
  std::deque<Pending> queue_;
  std::vector<Outcome> finished_;
  int next_ticket_ = 0;
};

}  // namespace multigoal
