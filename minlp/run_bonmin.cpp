// Bonmin in a worker process, and the parent that watches it.
//
// Stopping at the deadline (or on SIGTERM) takes three mechanisms, because Bonmin
// checks its own time limit only between nodes and on CPU time:
// - StopCheck, asked at every evaluation of the MINLP and at every Cbc event: it raises
//   Bonmin's abort flag, makes every further evaluation fail (so whatever NLP is running
//   ends, also the feasibility pump's, which check no flag) and stops the tree search;
// - an alarm at the deadline that sends the worker SIGINT, which Bonmin's own handler
//   turns into a stop of the search and of the MILPs of outer approximation, where
//   nothing is evaluated;
// - the parent's guard: a worker still running kGuard_s after the deadline is killed.
// Incumbents and progress reach the parent while Bonmin runs, so even a killed worker
// leaves its best order.

#include "minlp/run_bonmin.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <variant>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <unistd.h>

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonOsiTMINLPInterface.hpp>
#include <BonTNLPSolver.hpp>
#include <CbcEventHandler.hpp>
#include <CbcModel.hpp>
#include <CoinError.hpp>
#include <IpException.hpp>

#include "base/number_format.hpp"
#include "minlp/bonmin_minlp.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"

// Bonmin's own "stop everything" flag (libbonmin, BonCbc.cpp): its SIGINT handler sets
// it, and the NLPs of the tree search check it once per Ipopt iteration.
extern bool BonminAbortAll;

namespace multigoal {

using nlohmann::json;

namespace {

// How long the worker may run past the time limit before the parent kills it. Measured
// overruns with StopCheck and the alarm: 0.01-0.05 s for B-BB, 1.3 s for B-Hyb in a MILP
// of outer approximation (which, before the alarm, ran on until this guard killed it).
constexpr double kGuard_s = 3.0;
// Seconds between progress notes from the worker.
constexpr double kProgressInterval_s = 1.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // a double, unlike NAN
// |b - round(b)| below this counts as integral when an order is read from Bonmin's point.
constexpr double kIntegralityTolerance = 1e-4;

// Bonmin reports "no value" as a huge number (1e100 and above), not as an infinity.
json bonmin_value_or_null(double v) { return std::isfinite(v) && std::abs(v) < 1e99 ? json(v) : json(nullptr); }

template <typename T>
std::string join(const std::vector<T>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

const char* tminlp_status_name(Bonmin::TMINLP::SolverReturn s) {
  switch (s) {
    case Bonmin::TMINLP::SUCCESS: return "success";
    case Bonmin::TMINLP::INFEASIBLE: return "infeasible";
    case Bonmin::TMINLP::CONTINUOUS_UNBOUNDED: return "continuous_unbounded";
    case Bonmin::TMINLP::LIMIT_EXCEEDED: return "limit_exceeded";
    case Bonmin::TMINLP::USER_INTERRUPT: return "user_interrupt";
    case Bonmin::TMINLP::MINLP_ERROR: return "minlp_error";
  }
  return "unknown";
}

const char* mip_status_name(Bonmin::Bab::MipStatuses s) {
  switch (s) {
    case Bonmin::Bab::FeasibleOptimal: return "FeasibleOptimal";
    case Bonmin::Bab::ProvenInfeasible: return "ProvenInfeasible";
    case Bonmin::Bab::Feasible: return "Feasible";
    case Bonmin::Bab::UnboundedOrInfeasible: return "UnboundedOrInfeasible";
    case Bonmin::Bab::NoSolutionKnown: return "NoSolutionKnown";
    default: return "unknown";
  }
}

// ---------------------------------------------------------------------------------------
// Worker side: everything below up to run_bonmin runs in the child process.

// CPU seconds of this process: on a shared machine, wall time alone says little about
// how much work Bonmin did.
double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Notes to the parent, one JSON object per line on the progress pipe.
void send_note(int fd, const json& note) {
  const std::string line = note.dump() + "\n";
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the parent is gone; nothing to tell
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

// Why the worker stopped Bonmin: at the wall-clock deadline, or on SIGTERM/SIGINT.
// From then on every evaluation of the MINLP fails (BonminMinlp) and Bonmin's abort flag
// is up, so the NLP running ends at once and Bonmin's search at its next node.
struct StopCheck {
  double deadline = 0.0;  // monotonic_seconds; 0 = none
  double began = 0.0;
  int note_fd = -1;
  StopToken token;  // the worker's copy: the signal token sees the SIGINT it receives
  std::string stopped_by;

  bool check() {
    if (!stopped_by.empty()) return true;
    // The deadline first: the alarm below raises SIGINT at the deadline.
    if (deadline > 0 && monotonic_seconds() >= deadline) stopped_by = "time limit";
    else if (token.stop_requested()) stopped_by = "interrupt";
    if (stopped_by.empty()) return false;
    BonminAbortAll = true;
    send_note(note_fd, {{"stopping", {{"reason", stopped_by}, {"time_s", monotonic_seconds() - began}}}});
    return true;
  }
};

struct WorkerState {
  const AssignmentRelaxation* relax = nullptr;
  const CbcModel* main_model = nullptr;  // events of sub-models (heuristics) are ignored
  int note_fd = -1;
  double began = 0.0;
  StopCheck stop;
  double best_objective = std::numeric_limits<double>::infinity();
  json history = json::array();
  double last_progress = 0.0;
};

json order_json(const AssignmentRelaxation& relax, const double* x) {
  const auto order = relax.order(x, kIntegralityTolerance);
  return order ? json(*order) : json(nullptr);
}

// Watches Cbc's search in the worker: records each new incumbent (the model's best
// solution changes), sends a progress note every second, and stops the search once
// StopCheck says so. Cbc clones the handler; clones share the WorkerState.
class SearchWatcher : public CbcEventHandler {
 public:
  explicit SearchWatcher(WorkerState* state) : state_(state) {}
  CbcEventHandler* clone() const override { return new SearchWatcher(*this); }

  CbcAction event(CbcEvent which) override {
    if (model_ == nullptr || model_ != state_->main_model) return noAction;
    // Only events at which the incumbent is settled; a "before solution" event may
    // still reject it.
    if (which != node && which != treeStatus && which != solution && which != heuristicSolution &&
        which != endSearch)
      return noAction;
    WorkerState& s = *state_;
    const double now = monotonic_seconds();
    const double* best = model_->bestSolution();
    if (best != nullptr && model_->getObjValue() < s.best_objective) {
      s.best_objective = model_->getObjValue();
      const json entry = {{"time_s", now - s.began},
                          {"cpu_time_s", cpu_seconds()},
                          {"objective", s.best_objective},
                          {"order", order_json(*s.relax, best)},
                          {"nodes", model_->getNodeCount()}};
      s.history.push_back(entry);
      send_note(s.note_fd, {{"incumbent", entry}});
    }
    if (now - s.last_progress >= kProgressInterval_s) {
      s.last_progress = now;
      std::fflush(stdout);  // Bonmin's log, when it goes to stderr
      send_note(s.note_fd, {{"progress",
                             {{"time_s", now - s.began},
                              {"cpu_time_s", cpu_seconds()},
                              {"nodes", model_->getNodeCount()},
                              {"best_bound", bonmin_value_or_null(model_->getBestPossibleObjValue())}}}});
    }
    if (which == endSearch) return noAction;
    return s.stop.check() ? stop : noAction;
  }
  CbcAction event(CbcEvent which, void*) override { return event(which); }

 private:
  WorkerState* state_;
};

extern "C" void raise_interrupt(int) { ::kill(::getpid(), SIGINT); }

// At the deadline the worker sends itself SIGINT. During the search Bonmin's own SIGINT
// handler takes it: stop the main search at its next node, and the MILPs of outer
// approximation too, in which nothing is evaluated, so StopCheck never runs there.
// (Before the search it lands in the handler the worker inherited, which raises
// stop token; StopCheck then still says "time limit".)
void arm_deadline_alarm(double deadline) {
  if (deadline <= 0) return;
  struct sigaction action {};
  action.sa_handler = raise_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  ::sigaction(SIGALRM, &action, nullptr);
  const double left = std::max(1e-3, deadline - monotonic_seconds());
  itimerval timer{};
  timer.it_value.tv_sec = static_cast<time_t>(left);
  timer.it_value.tv_usec = static_cast<suseconds_t>((left - std::floor(left)) * 1e6);
  ::setitimer(ITIMER_REAL, &timer, nullptr);
}

void disarm_deadline_alarm() {
  const itimerval off{};
  ::setitimer(ITIMER_REAL, &off, nullptr);
}

// Bonmin prints its log on stdout: in the worker, stdout goes to stderr (the parent's
// stdout carries the summary) or, when the log is off, nowhere.
void redirect_output(bool bonmin_log) {
  std::fflush(nullptr);
  if (bonmin_log) {
    ::dup2(2, 1);
    return;
  }
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (null_fd < 0) return;
  ::dup2(null_fd, 1);
  ::dup2(null_fd, 2);
  ::close(null_fd);
}

// Sets an option that Bonmin's own MINLP defaults must not override (they are applied
// after ours, when the NLP solver is created): allow_clobber = false.
struct OptionSetter {
  Ipopt::OptionsList& list;
  json& record;
  std::vector<std::string>& refused;

  void text(const std::string& name, const std::string& value) {
    if (!list.SetStringValue(name, value, false)) refused.push_back(name + " " + value);
    record[name] = value;
  }
  void number(const std::string& name, double value) {
    if (!list.SetNumericValue(name, value, false)) refused.push_back(name + " " + format_number(value));
    record[name] = value;
  }
  void integer(const std::string& name, int value) {
    if (!list.SetIntegerValue(name, value, false)) refused.push_back(name + " " + std::to_string(value));
    record[name] = value;
  }
  void ipopt(const IpoptOption& option) {
    if (const auto* t = std::get_if<std::string>(&option.value)) text(option.name, *t);
    else if (const auto* n = std::get_if<double>(&option.value)) number(option.name, *n);
    else integer(option.name, std::get<int>(option.value));
  }
};

void set_options(Bonmin::BonminSetup& setup, const BonminOptions& o, json& record, std::vector<std::string>& refused) {
  OptionSetter set{*setup.options(), record, refused};
  set.text("bonmin.algorithm", o.algorithm);
  // The default stops the whole search at the first node NLP that fails; on this
  // non-convex problem some always do.
  set.text("bonmin.nlp_failure_behavior", "fathom");
  set.text("bonmin.variable_selection", o.variable_selection);
  if (o.heuristics == BonminOptions::Heuristics::None) {
    set.text("bonmin.heuristic_feasibility_pump", "no");
    set.text("bonmin.heuristic_dive_MIP_fractional", "no");
  }
  if (o.time_limit_s > 0) set.number("bonmin.time_limit", o.time_limit_s);
  if (o.node_limit > 0) set.integer("bonmin.node_limit", static_cast<int>(o.node_limit));
  if (o.cutoff > 0) set.number("bonmin.cutoff", o.cutoff);
  set.integer("bonmin.bb_log_level", o.bonmin_log ? 1 : 0);
  // A line every 10 nodes rather than 100: nodes take seconds here.
  set.integer("bonmin.bb_log_interval", 10);
  set.integer("bonmin.nlp_log_level", o.bonmin_log ? 1 : 0);
  // Ipopt as our own solves set it, for NlpOptions' defaults.
  for (const IpoptOption& option : ipopt_options(NlpOptions{})) set.ipopt(option);
}

json run_in_worker(const Instance& instance, const BonminOptions& options, double began, double deadline,
                   int note_fd, const StopToken& stop) {
  redirect_output(options.bonmin_log);
  const double t0 = monotonic_seconds();
  const AssignmentRelaxation relax(instance, options.setup);
  const std::vector<double> start = options.start_order.empty()
                                        ? relax.initial_point()
                                        : relax.initial_point_for_order(options.start_order, options.start_assignment);

  WorkerState state;
  state.relax = &relax;
  state.note_fd = note_fd;
  state.began = began;
  state.stop.deadline = deadline;
  state.stop.began = began;
  state.stop.note_fd = note_fd;
  state.stop.token = stop;
  state.last_progress = t0;
  Ipopt::SmartPtr<BonminMinlp> minlp = new BonminMinlp(relax, start, [&state] { return state.stop.check(); });
  arm_deadline_alarm(deadline);

  json reply = {{"status", "none"},      {"mip_status", nullptr}, {"objective", nullptr},
                {"best_bound", nullptr}, {"root_relaxation", nullptr}, {"nodes", nullptr},
                {"nlp_calls", nullptr},  {"order", nullptr},     {"error", nullptr}};
  json record = json::object();
  std::vector<std::string> refused;
  try {
    Bonmin::BonminSetup setup;
    setup.initializeOptionsAndJournalist();
    // Marks the options as read, so that a bonmin.opt in the working directory is not.
    setup.readOptionsString("");
    set_options(setup, options, record, refused);
    if (!refused.empty()) throw InputError("Bonmin refused the options: " + join(refused));
    setup.initialize(Ipopt::GetRawPtr(minlp));

    Bonmin::Bab bab;
    state.main_model = &bab.model();
    const SearchWatcher watcher(&state);
    bab.model().passInEventHandler(&watcher);
    bab(setup);

    reply["mip_status"] = mip_status_name(bab.mipStatus());
    reply["best_bound"] = bonmin_value_or_null(bab.bestBound());
    reply["root_relaxation"] = bonmin_value_or_null(bab.continuousRelaxation());
    reply["nodes"] = bab.numNodes();
    if (bab.bestSolution() != nullptr) {
      reply["objective"] = bonmin_value_or_null(bab.bestObj());
      reply["order"] = order_json(relax, bab.bestSolution());
      // An incumbent the watcher did not see (found outside the events it hears).
      if (bab.bestObj() < state.best_objective) {
        state.history.push_back({{"time_s", monotonic_seconds() - began},
                                 {"cpu_time_s", cpu_seconds()},
                                 {"objective", bab.bestObj()},
                                 {"order", reply["order"]},
                                 {"nodes", bab.numNodes()},
                                 {"seen_at_end", true}});
      }
    }
    long calls = 0;
    // B-BB searches with a copy of the NLP solver; the outer-approximation methods
    // solve their NLPs with the setup's own.
    auto* searched = dynamic_cast<Bonmin::OsiTMINLPInterface*>(bab.model().solver());
    Bonmin::OsiTMINLPInterface* nonlinear = setup.nonlinearSolver();
    if (searched != nullptr) calls += searched->nCallOptimizeTNLP();
    if (nonlinear != nullptr && nonlinear != searched) calls += nonlinear->nCallOptimizeTNLP();
    reply["nlp_calls"] = calls;
  } catch (Bonmin::TNLPSolver::UnsolvedError* e) {
    reply["error"] = "an NLP could not be solved (" + e->solverName() + ": " + e->errorName() + ")";
  } catch (const CoinError& e) {
    reply["error"] = "CoinError in " + e.className() + "::" + e.methodName() + ": " + e.message();
  } catch (const Ipopt::IpoptException& e) {
    reply["error"] = "Ipopt exception: " + e.Message();
  } catch (const std::exception& e) {
    reply["error"] = e.what();
  } catch (int code) {
    reply["error"] = "Bonmin threw the integer " + std::to_string(code);
  } catch (...) {
    reply["error"] = "Bonmin threw an unknown exception";
  }
  disarm_deadline_alarm();
  const BonminMinlp::Final& finished = minlp->final_solution();
  if (finished.called) reply["status"] = tminlp_status_name(finished.status);
  reply["stopped_by"] = state.stop.stopped_by.empty() ? json(nullptr) : json(state.stop.stopped_by);
  reply["history"] = state.history;
  reply["options"] = record;
  reply["wall_time_s"] = monotonic_seconds() - t0;
  reply["cpu_time_s"] = cpu_seconds();
  std::fflush(stdout);
  std::fflush(stderr);
  return reply;
}

// ---------------------------------------------------------------------------------------
// Parent side.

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
    case SearchOutcome::SolverLimit: return Status::IterationLimit;
    case SearchOutcome::Complete: return Status::Infeasible;
    case SearchOutcome::Failed: return Status::NumericalFailure;
  }
  return Status::NumericalFailure;
}

}  // namespace

const std::vector<std::string>& bonmin_algorithms() {
  static const std::vector<std::string> names = {"B-BB", "B-Hyb", "B-OA", "B-QG", "B-iFP", "B-Ecp"};
  return names;
}

const std::vector<std::string>& bonmin_variable_selections() {
  static const std::vector<std::string> names = {
      "most-fractional",      "strong-branching",      "reliability-branching", "qp-strong-branching",
      "lp-strong-branching",  "nlp-strong-branching",  "osi-simple",            "osi-strong", "random"};
  return names;
}

const char* to_string(BonminOptions::Heuristics heuristics) {
  return heuristics == BonminOptions::Heuristics::None ? "none" : "bonmin";
}

const OptionTable<BonminOptions>& bonmin_option_table() {
  using namespace option_range;
  using O = BonminOptions;
  using H = BonminOptions::Heuristics;
  using A = AssignmentStart;
  static const OptionTable<O> table =
      OptionTable<O>()
          .text("algorithm", "--algorithm", &O::algorithm,
                "Bonmin's algorithm; all but B-BB use outer approximation, which assumes convexity: on this problem "
                "they may fail or stop at a wrong order",
                bonmin_algorithms())
          .text("variable_selection", "--variable-selection", &O::variable_selection,
                "Bonmin's branching variable selection", bonmin_variable_selections())
          .choice("heuristics", "--heuristics", &O::heuristics,
                  {{to_string(H::BonminDefault), H::BonminDefault}, {to_string(H::None), H::None}},
                  "bonmin (Bonmin's own for the algorithm; B-BB: feasibility pump and MIP dive at the root, which "
                  "can take minutes on 12 waypoints) or none")
          .number("time_limit_s", "--time-limit", &O::time_limit_s, at_least(0),
                  "Wall-clock limit for Bonmin's search [s]; the re-solve of its order comes after", "none")
          .number("node_limit", "--node-limit", &O::node_limit, closed(1, INT_MAX), "Bonmin's node limit", "none")
          .nested(&O::setup, relaxation_setup_option_table(), "")
          .nested(&O::mesh, mesh_option_table(), "mesh")
          .number("cutoff", "--cutoff", &O::cutoff, at_least(0),
                  "Bonmin's cutoff: prune nodes whose relaxation reaches this energy (e.g. a heuristic's)", "none")
          .choice("start_assignment", "--start-assignment", &O::start_assignment,
                  {{"uniform", A::Uniform}, {"permutation", A::Permutation}},
                  "b of the root NLP's start: uniform (1/N) or the permutation of --start-order");
  return table;
}

void BonminOptions::validate(const Instance& instance) const {
  bonmin_option_table().validate(*this);
  if (!start_order.empty()) {
    try {
      check_visit_order(instance, start_order);
    } catch (const InputError& e) {
      throw InputError(std::string("start_order (--start-order): ") + e.what());
    }
  }
  check_min_phase_duration(instance, setup.min_phase_duration);
}

nlohmann::json BonminOptions::to_json() const {
  nlohmann::json j = bonmin_option_table().to_json(*this);
  j["start_order"] = start_order;
  return j;
}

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
      return run_in_worker(instance, options, began, deadline, note_fd, stop);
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
    hooks.on_stop = [&](RunEnd) { known.interrupted = true; };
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
    r.instance = instance;
    r.status = best_order ? Status::Interrupted : status_without_order(outcome);
    if (best_order) r.order = *best_order;
    r.energy = std::numeric_limits<double>::quiet_NaN();
  }
  r.method = "bonmin";
  r.search = outcome;

  // --- extras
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
  r.extra["bonmin"] = bonmin;
  r.extra["params"] = options.to_json();

  json history = json::array();
  for (const json& e : known.history)
    history.push_back({{"time_s", e["time_s"]}, {"energy", e["objective"]}, {"order", e["order"]}});
  const json best_bound = bonmin["best_bound"];
  r.extra["nodes"] = bonmin["nodes"];  // null when the worker said nothing about them
  r.extra["best_bound"] = best_bound;
  r.extra["gap"] = std::isfinite(bonmin_objective) && best_bound.is_number() && bonmin_objective != 0
                       ? json((bonmin_objective - best_bound.get<double>()) / std::abs(bonmin_objective))
                       : json(nullptr);
  r.extra["time_to_incumbent_s"] = known.history.empty() ? json(nullptr) : known.history.back()["time_s"];
  r.extra["incumbent_history"] = history;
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
