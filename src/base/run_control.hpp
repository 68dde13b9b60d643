#pragma once
// What stops a run, passed to it: the clock deadlines are measured on, and a stop token.
// Every solver and search checks the token it was given (Ipopt between iterations, the
// task runner between outcomes, the searches between steps); none reads a global. The
// command line gives every method the token SIGINT and SIGTERM set; a caller may give
// another and stop the run itself.

#include <atomic>
#include <memory>

namespace multigoal {

// Seconds on the monotonic clock, which every process of the machine shares: a deadline
// computed in a parent means the same instant in its worker processes.
double monotonic_seconds();

class StopToken {
 public:
  StopToken();  // a token of its own, stopped only by request_stop()
  bool stop_requested() const { return flag_->load(); }
  // Copies share the request. A worker process forked after a token was made has its own
  // copy of the flag: the parent stops it through its pool (task_runner.hpp), and the
  // signal token through the signal each process receives.
  void request_stop() const { flag_->store(true); }

  // The token SIGINT and SIGTERM set (the command line installs the handlers).
  static const StopToken& signals();
  // For a signal handler: sets the signal token (async-signal-safe).
  static void signal_stop();

 private:
  explicit StopToken(std::shared_ptr<std::atomic<bool>> flag) : flag_(std::move(flag)) {}
  std::shared_ptr<std::atomic<bool>> flag_;
};

}  // namespace multigoal
