#pragma once
// The one protocol between a search and its worker processes for a fixed-order solve: what
// the parent asks (SolveTask), what the worker sends back (SolveReply), one codec for both
// and one policy for what a reply carries. A reply never carries the instance (the parent
// has it) nor the trajectory (two samples stand in for it): the parent samples the one
// result it keeps from the reply's final point (keep_solution), and asks for that point
// only where it may keep the result. The first pass's primal-dual point, which a warm
// start of a neighbour builds on, comes only when asked.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "collocation/transcription.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"

namespace multigoal {

struct SolveTask {
  std::vector<int> order;
  double deadline = 0.0;  // monotonic_seconds; 0 = none. A task started after it is skipped
  // The initial guess, when not the options' (ignored with a warm start).
  std::optional<DurationGuess> guess;
  // A warm start from a solved neighbour: its order and its first pass's primal-dual point
  // (SolveReply::point); with warm_duals its duals too, else only its primal point.
  std::vector<int> base_order;
  std::optional<NlpPoint> base;
  bool warm_duals = false;
  // The final point comes back when the energy is at most this (+inf: always; -inf: never):
  // a search asks for it only where it may keep the result.
  double final_x_if_at_most = std::numeric_limits<double>::infinity();
  bool want_point = false;  // the first pass's primal-dual point, for warm starts
};

struct SolveReply {
  std::string skipped;  // not empty: the task did not run, and why
  Result result;        // the solve's result, with two trajectory samples
  std::vector<double> final_x;    // the last pass's primal point, when asked and solved
  std::optional<NlpPoint> point;  // the first pass's primal-dual point, when asked and solved
};

nlohmann::json solve_task_to_json(const SolveTask& task);
SolveTask solve_task_from_json(const nlohmann::json& j);
nlohmann::json solve_reply_to_json(const SolveReply& reply);
// `instance` is the one the task was solved on (the reply does not carry it).
SolveReply solve_reply_from_json(const nlohmann::json& j, const Instance& instance);

// The worker's side: the task solved under `options` (its time limit shortened to the
// task's deadline). `layout` (may be null) keeps one transcription of the instance across
// a worker's warm-started tasks: its sparsity is the same for every order.
SolveReply run_solve_task(const Instance& instance, const FixedOrderOptions& options, const SolveTask& task,
                          const StopToken& stop, std::unique_ptr<FixedOrderTranscription>* layout = nullptr);

// The parent's side: the reply's result with its trajectory sampled from its final point
// (options as the worker solved with, but for the samples).
Result keep_solution(const Instance& instance, const FixedOrderOptions& options, SolveReply&& reply);

}  // namespace multigoal
