// Bonmin in a worker process (the parent that watches it: run_bonmin.cpp).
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

#include "minlp/bonmin_worker.hpp"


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

// Bonmin's own "stop everything" flag (libbonmin, BonCbc.cpp): its SIGINT handler sets
// it, and the NLPs of the tree search check it once per Ipopt iteration.
extern bool BonminAbortAll;

namespace multigoal {

using nlohmann::json;

json bonmin_value_or_null(double v) { return std::isfinite(v) && std::abs(v) < 1e99 ? json(v) : json(nullptr); }

namespace {


// Seconds between progress notes from the worker.
constexpr double kProgressInterval_s = 1.0;
// |b - round(b)| below this counts as integral when an order is read from Bonmin's point.
constexpr double kIntegralityTolerance = 1e-4;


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

}  // namespace

json run_bonmin_in_worker(const Instance& instance, const BonminOptions& options, double began, double deadline,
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

}  // namespace multigoal
