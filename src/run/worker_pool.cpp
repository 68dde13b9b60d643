#include "run/worker_pool.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/run_control.hpp"
#include "run/worker_message.hpp"

namespace multigoal {

namespace {

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::read(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool send_message(int fd, const nlohmann::json& j) {
  const std::string bytes = encode_message(j);
  return write_all(fd, bytes.data(), bytes.size());
}

bool receive_message(int fd, nlohmann::json& j) {
  std::string bytes(kMessageHeaderSize, '\0');
  if (!read_all(fd, bytes.data(), bytes.size())) return false;
  const std::optional<std::uint64_t> size = message_body_size(bytes);
  if (!size) return false;
  bytes.resize(kMessageHeaderSize + *size);
  if (!read_all(fd, bytes.data() + kMessageHeaderSize, *size)) return false;
  return decode_message(bytes, j);
}

std::string describe_exit(int wstatus) {
  if (WIFSIGNALED(wstatus)) return std::string("killed by signal ") + std::to_string(WTERMSIG(wstatus)) + " (" +
                                   strsignal(WTERMSIG(wstatus)) + ")";
  if (WIFEXITED(wstatus)) return "exited with code " + std::to_string(WEXITSTATUS(wstatus));
  return "ended";
}

}  // namespace

int resolve_jobs(int jobs) {
  if (jobs > 0) return jobs;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

WorkerPool::WorkerPool(int workers, Handler handler) : handler_(std::move(handler)) {
  if (workers < 1) throw std::invalid_argument("WorkerPool: workers must be >= 1");
  // A worker that dies while we write to it must not kill the parent.
  ::signal(SIGPIPE, SIG_IGN);
  workers_.resize(workers);
  for (auto& w : workers_) spawn(w);
}

WorkerPool::~WorkerPool() {
  // Killed rather than sent EOF: children forked by a later pool hold copies of this
  // pool's pipe ends, so an idle child here might never see EOF.
  for (auto& w : workers_) {
    if (w.pid <= 0) continue;
    ::close(w.to_child);
    ::close(w.from_child);
    ::kill(w.pid, SIGKILL);
    int status = 0;
    ::waitpid(w.pid, &status, 0);
  }
}

void WorkerPool::spawn(Worker& w) {
  int down[2], up[2];
  if (::pipe(down) != 0 || ::pipe(up) != 0) throw std::runtime_error("WorkerPool: pipe failed");
  // Output still buffered in the parent would otherwise be written again by a child.
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("WorkerPool: fork failed");
  if (pid == 0) {
    // Child: keep only its own two pipe ends, so the parent sees EOF when it dies.
    for (const auto& other : workers_) {
      if (other.pid > 0) {
        ::close(other.to_child);
        ::close(other.from_child);
      }
    }
    ::close(down[1]);
    ::close(up[0]);
    nlohmann::json task;
    while (receive_message(down[0], task)) {
      nlohmann::json reply;
      try {
        reply = handler_(task);
      } catch (const std::exception& e) {
        reply = {{"worker_error", e.what()}};
      }
      if (!send_message(up[1], reply)) break;
    }
    ::_exit(0);  // no destructors or atexit handlers of the parent's state
  }
  ::close(down[0]);
  ::close(up[1]);
  w.pid = pid;
  w.to_child = down[1];
  w.from_child = up[0];
  w.ticket = -1;
}

void WorkerPool::retire(Worker& w, const std::string& why, std::vector<Outcome>& done) {
  ::kill(w.pid, SIGKILL);
  int status = 0;
  ::waitpid(w.pid, &status, 0);
  ::close(w.to_child);
  ::close(w.from_child);
  if (w.ticket >= 0) {
    Outcome o;
    o.ticket = w.ticket;
    o.ok = false;
    o.failure = why.empty() ? "worker process " + describe_exit(status) : why;
    o.wall_time_s = monotonic_seconds() - w.started;
    done.push_back(std::move(o));
  }
  w.pid = -1;
  spawn(w);
}

int WorkerPool::submit(nlohmann::json task, double budget_s) {
  const int ticket = next_ticket_++;
  queue_.push_back({ticket, std::move(task), budget_s});
  dispatch();
  return ticket;
}

int WorkerPool::cancel_queued() {
  const int n = static_cast<int>(queue_.size());
  queue_.clear();
  return n;
}

std::vector<int> WorkerPool::queued_tickets() const {
  std::vector<int> tickets;
  for (const Pending& p : queue_) tickets.push_back(p.ticket);
  return tickets;
}

void WorkerPool::kill_running(const std::string& why) {
  for (auto& w : workers_)
    if (w.ticket >= 0) retire(w, why, finished_);
}

int WorkerPool::running() const {
  return static_cast<int>(std::count_if(workers_.begin(), workers_.end(), [](const Worker& w) { return w.ticket >= 0; }));
}

void WorkerPool::dispatch() {
  for (auto& w : workers_) {
    if (queue_.empty()) return;
    if (w.ticket >= 0) continue;
    Pending p = std::move(queue_.front());
    queue_.pop_front();
    w.ticket = p.ticket;
    w.started = monotonic_seconds();
    w.budget = p.budget;
    if (!send_message(w.to_child, p.task)) retire(w, "", finished_);
  }
}

std::optional<WorkerPool::Outcome> WorkerPool::wait_any(double timeout_s) {
  const double until = timeout_s < 0 ? -1.0 : monotonic_seconds() + timeout_s;
  while (true) {
    dispatch();
    if (!finished_.empty()) {
      Outcome o = std::move(finished_.front());
      finished_.erase(finished_.begin());
      return o;
    }
    if (running() == 0) return std::nullopt;

    // Sleep until a reply, the next budget expiry, or the caller's timeout.
    double wake = until;
    std::vector<pollfd> fds;
    std::vector<Worker*> owners;
    for (auto& w : workers_) {
      if (w.ticket < 0) continue;
      fds.push_back({w.from_child, POLLIN, 0});
      owners.push_back(&w);
      if (w.budget > 0) wake = wake < 0 ? w.started + w.budget : std::min(wake, w.started + w.budget);
    }
    const double wait = wake < 0 ? -1.0 : std::max(0.0, wake - monotonic_seconds());
    const int ms = wait < 0 ? -1 : static_cast<int>(std::ceil(wait * 1000.0));
    const int ready = ::poll(fds.data(), fds.size(), ms);
    if (ready < 0 && errno != EINTR) throw std::runtime_error("WorkerPool: poll failed");

    const double t = monotonic_seconds();
    for (std::size_t i = 0; i < fds.size(); ++i) {
      Worker& w = *owners[i];
      if (ready > 0 && (fds[i].revents & (POLLIN | POLLHUP | POLLERR))) {
        nlohmann::json reply;
        if (receive_message(w.from_child, reply)) {
          Outcome o;
          o.ticket = w.ticket;
          o.wall_time_s = t - w.started;
          if (reply.contains("worker_error")) {
            o.failure = "handler error: " + reply["worker_error"].get<std::string>();
          } else {
            o.ok = true;
            o.reply = std::move(reply);
          }
          finished_.push_back(std::move(o));
          w.ticket = -1;
        } else {
          retire(w, "", finished_);
        }
      } else if (w.budget > 0 && t >= w.started + w.budget) {
        retire(w, "overran its budget of " + std::to_string(w.budget) + " s and was killed", finished_);
      }
    }
    if (finished_.empty() && until >= 0 && monotonic_seconds() >= until) return std::nullopt;
  }
}

std::vector<WorkerPool::Outcome> WorkerPool::run_all(const std::vector<nlohmann::json>& tasks, double budget_s,
                                                     const std::function<void(const Outcome&)>& on_done) {
  std::vector<int> tickets;
  for (const auto& t : tasks) tickets.push_back(submit(t, budget_s));
  std::vector<Outcome> outcomes(tasks.size());
  std::size_t done = 0;
  while (done < tasks.size()) {
    std::optional<Outcome> o = wait_any(-1.0);
    if (!o) break;  // queued work was cancelled
    const auto it = std::find(tickets.begin(), tickets.end(), o->ticket);
    if (it == tickets.end()) continue;
    if (on_done) on_done(*o);
    outcomes[it - tickets.begin()] = std::move(*o);
    ++done;
  }
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (outcomes[i].ticket >= 0) continue;
    outcomes[i].ticket = tickets[i];
    outcomes[i].failure = "not run: cancelled before a worker took it";
  }
  return outcomes;
}

}  // namespace multigoal
