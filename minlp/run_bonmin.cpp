// The Bonmin reference: the parent that runs Bonmin in a worker process
// (bonmin_worker.cpp), reads its notes while it runs, guards its deadline and re-solves
// its best order. A worker still running kGuard_s after the deadline is killed; the
// notes have brought its best order already.

#include "minlp/run_bonmin.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "base/json_fields.hpp"
#include "base/number_format.hpp"
#include "base/relative_gap.hpp"
#include "minlp/bonmin_worker.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {

using nlohmann::json;

namespace {

// How long the worker may run past the time limit before the parent kills it. Measured
// overruns with StopCheck and the alarm: 0.01-0.05 s for B-BB, 1.3 s for B-Hyb in a MILP
// of outer approximation (which, before the alarm, ran on until this guard killed it).
constexpr double kGuard_s = 3.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // a double, unlike NAN

// Reads the worker's notes without blocking.
class NoteReader {
 public:
  explicit NoteReader(int fd) : fd_(fd) { ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK); }

  std::vector<json> drain() {
    char chunk[4096];
    while (true) {
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
    std::vector<json> notes;
    std::size_t end;
    while ((end = buffer_.find('\n')) != std::string::npos) {
      json j = json::parse(buffer_.substr(0, end), nullptr, false);
      buffer_.erase(0, end + 1);
      if (!j.is_discarded()) notes.push_back(std::move(j));
    }
    return notes;
  }

 private:
  int fd_;
  std::string buffer_;
};

struct Pipe {
  int read_end = -1, write_end = -1;
  Pipe() {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("run_bonmin: pipe failed");
    read_end = fds[0];
    write_end = fds[1];
  }
  ~Pipe() {
    ::close(read_end);
    ::close(write_end);
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
};

// What the parent knows of the run, from the notes and the reply.
struct Known {
  json history = json::array();  // incumbents, as the worker sent them
  json last_progress;            // the latest progress note
  std::optional<json> reply;     // the worker's answer, when it gave one
  std::string worker_failure;    // why it did not
  bool failed_past_deadline = false;  // it failed after the deadline: the guard killed it
  bool interrupted = false;      // SIGINT/SIGTERM in the parent
};

SearchOutcome outcome_of(const Known& k, const BonminOptions& o) {
  using O = SearchOutcome;
  if (k.interrupted) return O::Interrupted;
  if (!k.reply) return k.failed_past_deadline ? O::TimeLimit : O::Failed;
  const json& r = *k.reply;
  const std::string stopped_by = r["stopped_by"].is_string() ? r["stopped_by"].get<std::string>() : "";
  if (stopped_by == "interrupt") return O::Interrupted;
  if (stopped_by == "time limit") return O::TimeLimit;
  if (!r["error"].is_null()) return O::Failed;
  const std::string status = r.value("status", "none");
  if (status == "success" || status == "infeasible") return O::Complete;
  if (status == "limit_exceeded") {
    const long nodes = r["nodes"].is_number() ? r["nodes"].get<long>() : 0;
    if (o.node_limit > 0 && nodes >= o.node_limit) return O::NodeLimit;
    // bonmin.time_limit counts CPU seconds.
    const double cpu = r["cpu_time_s"].is_number() ? r["cpu_time_s"].get<double>() : 0.0;
    if (o.time_limit_s > 0 && cpu >= 0.95 * o.time_limit_s) return O::TimeLimit;
    // A limit of Bonmin's own: B-Ecp, for one, says "Exiting on maximum time" within
    // a second whatever the time limit.
    return O::SolverLimit;
  }
  if (status == "user_interrupt") return O::Interrupted;
  return O::Failed;
}

// The status of a result without an order: why there is none.
Status status_without_order(SearchOutcome outcome) {
  switch (outcome) {
    case SearchOutcome::Interrupted: return Status::Interrupted;
    case SearchOutcome::TimeLimit: return Status::TimeLimit;
    case SearchOutcome::NodeLimit:
    case SearchOutcome::SolveLimit:
    case SearchOutcome::SolverLimit: return Status::IterationLimit;
    case SearchOutcome::Complete: return Status::Infeasible;
    case SearchOutcome::Failed: return Status::NumericalFailure;
  }
  return Status::NumericalFailure;
}

}  // namespace

Result run_bonmin(const Instance& instance, const BonminOptions& options,
                  const std::function<void(const std::string&)>& log, const StopToken& stop) {
  options.validate(instance);
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };
  FixedOrderOptions resolve;
  resolve.segments = options.setup.segments;
  resolve.min_phase_duration = options.setup.min_phase_duration;
  resolve.mesh = options.mesh;

  const double began = monotonic_seconds();
  const double deadline = options.time_limit_s > 0 ? began + options.time_limit_s : 0.0;
  Known known;
  const Pipe notes;
  NoteReader reader(notes.read_end);
  auto take_notes = [&] {
    for (json& n : reader.drain()) {
      if (n.contains("incumbent")) {
        const json& e = n["incumbent"];
        known.history.push_back(e);
        const std::string order = e["order"].is_array() ? format_order(e["order"].get<std::vector<int>>()) : "?";
        say("incumbent " + format_number(e.value("objective", kNaN)) + " at " + format_number(e.value("time_s", 0.0)) +
            " s, node " + std::to_string(e.value("nodes", 0)) + ": order " + order);
      } else if (n.contains("progress")) {
        known.last_progress = n["progress"];
      } else if (n.contains("stopping")) {
        say("stopping Bonmin (" + n["stopping"].value("reason", std::string()) + ") at " +
            format_number(n["stopping"].value("time_s", 0.0)) +
            " s: its evaluations fail from now on, so the errors it reports next are expected");
      }
    }
  };

  {
    const int note_fd = notes.write_end;
    WorkerPool pool(1, [&instance, &options, began, deadline, note_fd, stop](const json&) {
      return run_bonmin_in_worker(instance, options, began, deadline, note_fd, stop);
    });
    TaskRunner runner(pool);
    runner.submit(json::object(), options.time_limit_s > 0 ? options.time_limit_s + kGuard_s : 0.0);
    // No deadline here: the worker stops Bonmin itself, and the task's budget is the guard.
    RunLimits limits;
    limits.stop = &stop;
    limits.interrupt_grace_s = 0.0;  // an interrupt kills the worker at once
    RunHooks hooks;
    bool answered = false;
    hooks.on_outcome = [&](WorkerPool::Outcome& outcome) {
      answered = true;
      if (outcome.ok) known.reply = std::move(outcome.reply);
      else {
        known.worker_failure = outcome.failure;
        known.failed_past_deadline = deadline > 0 && monotonic_seconds() >= deadline;
      }
    };
    hooks.on_stop = [&](SearchOutcome) { known.interrupted = true; };
    hooks.tick = take_notes;
    runner.run(limits, hooks);
    if (!answered && !known.interrupted) known.worker_failure = "the worker ended without an answer";
  }
  take_notes();

  // The best order: Bonmin's final answer, else the last incumbent it announced.
  std::optional<std::vector<int>> best_order;
  double bonmin_objective = kNaN;
  if (known.reply) {
    const json& r = *known.reply;
    if (r["order"].is_array()) best_order = r["order"].get<std::vector<int>>();
    if (r["objective"].is_number()) bonmin_objective = r["objective"].get<double>();
    if (r["history"].is_array() && r["history"].size() > known.history.size()) known.history = r["history"];
  }
  // A reply without an order (Bonmin stopped by its time limit says "none" even with an
  // incumbent: LIN-18B, 600 s) leaves the incumbents the worker sent as they came.
  if (!best_order) {
    for (auto it = known.history.rbegin(); it != known.history.rend(); ++it)
      if ((*it)["order"].is_array()) {
        best_order = (*it)["order"].get<std::vector<int>>();
        bonmin_objective = (*it).value("objective", kNaN);
        break;
      }
  }
  const SearchOutcome outcome = outcome_of(known, options);
  const double search_time = monotonic_seconds() - began;

  Result r;
  bool resolved = false;
  if (best_order && !known.interrupted) {
    r = solve_fixed_order(instance, *best_order, resolve, stop);
    resolved = true;
  } else {
    r = unsolved_result(instance, best_order.value_or(std::vector<int>{}),
                        best_order ? Status::Interrupted : status_without_order(outcome));
  }
  r.method = "bonmin";
  r.search = outcome;

  // --- the report
  const json reply = known.reply ? *known.reply : json::object();
  auto from_reply = [&](const char* key) -> json {
    if (reply.contains(key)) return reply[key];
    if (known.last_progress.is_object() && known.last_progress.contains(key)) return known.last_progress[key];
    return nullptr;
  };
  json bonmin = {{"algorithm", options.algorithm},
                 {"variable_selection", options.variable_selection},
                 {"heuristics", to_string(options.heuristics)},
                 {"status", reply.value("status", std::string("none"))},
                 {"mip_status", from_reply("mip_status")},
                 {"objective", bonmin_value_or_null(bonmin_objective)},
                 {"best_bound", from_reply("best_bound")},
                 {"root_relaxation", from_reply("root_relaxation")},
                 {"nodes", from_reply("nodes")},
                 {"nlp_calls", from_reply("nlp_calls")},
                 {"wall_time_s", known.reply ? reply["wall_time_s"] : json(search_time)},
                 {"cpu_time_s", from_reply("cpu_time_s")},
                 {"stopped_by", known.interrupted ? json("interrupt") : from_reply("stopped_by")},
                 {"worker_failure", known.worker_failure.empty() ? json(nullptr) : json(known.worker_failure)},
                 {"error", from_reply("error")},
                 {"options", from_reply("options")},
                 {"incumbent_history", known.history},
                 {"note", "Bonmin's objective and bound are those of a local NLP search on a non-convex "
                          "relaxation, not certificates; energy is the re-solve of its best order"}};
  if (resolved) bonmin["resolved_energy"] = has_solution(r.status) ? json(r.energy) : json(nullptr);
  auto report = std::make_shared<TreeSearchReport>();
  const json best_bound = bonmin["best_bound"];
  const json nodes = bonmin["nodes"];  // null when the worker said nothing about them
  if (const std::optional<long> count = json_count(nodes)) report->nodes = *count;
  report->best_bound = best_bound.is_number() ? best_bound.get<double>() : kNaN;
  report->gap = best_bound.is_number() ? relative_gap(bonmin_objective, best_bound.get<double>()) : kNaN;
  if (!std::isfinite(report->gap)) report->gap = kNaN;
  for (const json& e : known.history) {
    IncumbentRecord record;
    record.time_s = e["time_s"].is_number() ? e["time_s"].get<double>() : kNaN;
    record.energy = e["objective"].is_number() ? e["objective"].get<double>() : kNaN;
    if (e["order"].is_array()) record.order = e["order"].get<std::vector<int>>();
    report->incumbent_history.push_back(std::move(record));
  }
  report->time_to_incumbent_s = report->incumbent_history.empty() ? kNaN : report->incumbent_history.back().time_s;
  report->bonmin = BonminRecord{bonmin, options.to_json()};
  r.report = std::move(report);
  r.nlp_solves = (bonmin["nlp_calls"].is_number() ? bonmin["nlp_calls"].get<int>() : 0) + (resolved ? 1 : 0);
  r.wall_time_s = monotonic_seconds() - began;

  std::string line = std::string("done (") + to_string(outcome) + ", Bonmin " + bonmin["status"].get<std::string>() + "): ";
  line += best_order ? "order " + format_order(*best_order) + ", Bonmin objective " + format_number(bonmin_objective)
                     : std::string("no order");
  if (resolved) line += ", re-solved " + std::string(to_string(r.status)) +
                        (has_solution(r.status) ? " " + format_number(r.energy) : std::string());
  if (!known.worker_failure.empty()) line += "; worker: " + known.worker_failure;
  if (reply.contains("error") && reply["error"].is_string()) line += "; Bonmin: " + reply["error"].get<std::string>();
  say(line + ", " + format_number(search_time) + " s");
  return r;
}

}  // namespace multigoal
