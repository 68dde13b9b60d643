#include "branch_and_bound.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

#include "fixed_order_solver.hpp"
#include "nlp_solve.hpp"

namespace multigoal {

void BranchAndBoundOptions::validate() const {
  if (!(std::isfinite(time_limit_s) && time_limit_s >= 0.0))
    throw InputError("branch-and-bound: time_limit_s must be finite and >= 0, got " + std::to_string(time_limit_s));
  if (node_limit < 0)
    throw InputError("branch-and-bound: node_limit must be >= 0, got " + std::to_string(node_limit));
  if (setup.segments < 1)
    throw InputError("branch-and-bound: setup.segments must be >= 1, got " + std::to_string(setup.segments));
  if (!(std::isfinite(setup.min_phase_duration) && setup.min_phase_duration > 0.0))
    throw InputError("branch-and-bound: setup.min_phase_duration must be finite and > 0, got " +
                     std::to_string(setup.min_phase_duration));
  if (node_selection != NodeSelection::DepthFirst && node_selection != NodeSelection::BestBound)
    throw InputError("branch-and-bound: node_selection is not a known value");
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Node {
  std::vector<int> prefix;  // waypoint indices j of the fixed visits 0..d-1
  double bound = -kInf;     // the parent's relaxation value (a relaxation value, not a proof)
  std::shared_ptr<const std::vector<double>> start;  // the parent's relaxation solution
  long seq = 0;             // creation order, for tie-breaking
};

enum class Stop { None, TimeLimit, NodeLimit, Interrupted };

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string format_value(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log) {
  options.validate();
  FixedOrderOptions fixed_options;
  fixed_options.segments = options.setup.segments;
  fixed_options.min_phase_duration = options.setup.min_phase_duration;
  fixed_options.validate(instance);

  const double t0 = monotonic_seconds();
  const double deadline = options.time_limit_s > 0 ? t0 + options.time_limit_s : 0.0;
  auto elapsed = [&] { return monotonic_seconds() - t0; };
  auto out_of_time = [&] { return deadline > 0 && monotonic_seconds() >= deadline; };

  AssignmentRelaxation relax(instance, options.setup);
  const int n = relax.num_waypoints();

  // --- incumbent and the cache of solved orders (waypoint ids -> energy, inf on failure)
  std::map<std::vector<int>, double> solved;
  Result incumbent;
  bool have_incumbent = false;
  double incumbent_energy = kInf;
  nlohmann::json history = nlohmann::json::array();
  long nlp_solves = 0;
  Stop stop = Stop::None;

  auto ids_of = [&](const std::vector<int>& indices) {
    std::vector<int> ids;
    for (int j : indices) ids.push_back(relax.waypoint_id(j));
    return ids;
  };

  // Solves the complete order (waypoint ids) unless it is cached; updates the incumbent.
  // Leaves the order uncached when the solve was cut short by the deadline or a signal.
  auto try_order = [&](const std::vector<int>& ids) {
    if (solved.count(ids)) return;
    FixedOrderOptions o = fixed_options;
    if (deadline > 0 && !limit_to_deadline(o, deadline)) {
      stop = Stop::TimeLimit;
      return;
    }
    Result r = solve_fixed_order(instance, ids, o);
    nlp_solves += std::max(1, r.nlp_solves);
    if (r.status == Status::Interrupted) {
      stop = Stop::Interrupted;
      return;
    }
    if (r.status == Status::TimeLimit && out_of_time()) {
      stop = Stop::TimeLimit;
      return;
    }
    const bool ok = has_solution(r.status);
    solved[ids] = ok ? r.energy : kInf;
    if (ok && r.energy < incumbent_energy) {
      incumbent_energy = r.energy;
      incumbent = std::move(r);
      have_incumbent = true;
      history.push_back({{"time_s", elapsed()}, {"energy", incumbent_energy}, {"order", ids}});
    }
  };

  // Greedy completion of a partial order by the largest b of the relaxation (a rounding).
  auto round_order = [&](const std::vector<int>& prefix, const std::vector<double>& x) {
    const Eigen::MatrixXd b = relax.assignment(x.data());
    std::vector<int> order = prefix;
    std::vector<bool> used(n, false);
    for (int j : prefix) used[j] = true;
    for (int k = static_cast<int>(prefix.size()); k < n; ++k) {
      int best = -1;
      for (int j = 0; j < n; ++j)
        if (!used[j] && (best < 0 || b(k, j) > b(k, best))) best = j;
      used[best] = true;
      order.push_back(best);
    }
    return order;
  };

  auto fixings_of = [&](const std::vector<int>& prefix) {
    std::vector<AssignmentFixing> f;
    for (int k = 0; k < static_cast<int>(prefix.size()); ++k) {
      const int jk = prefix[k];
      for (int j = 0; j < n; ++j) f.push_back({k, j, j == jk ? 1.0 : 0.0});
      for (int kk = 0; kk < n; ++kk)
        if (kk != k) f.push_back({kk, jk, 0.0});
    }
    return f;
  };

  std::vector<Node> open;
  long seq = 0;
  open.push_back(Node{{}, -kInf, nullptr, seq++});
  long nodes = 0, pruned = 0, relaxation_failures = 0;

  auto pop_node = [&]() {
    std::size_t pick = open.size() - 1;  // depth first: the last pushed
    if (options.node_selection == BranchAndBoundOptions::NodeSelection::BestBound) {
      for (std::size_t i = 0; i < open.size(); ++i) {
        const Node &a = open[i], &p = open[pick];
        if (a.bound < p.bound || (a.bound == p.bound && a.seq > p.seq)) pick = i;
      }
    }
    Node node = std::move(open[pick]);
    open.erase(open.begin() + static_cast<std::ptrdiff_t>(pick));
    return node;
  };
  auto open_bound = [&] {
    double b = kInf;
    for (const Node& node : open) b = std::min(b, node.bound);
    return b;
  };
  auto progress = [&](const char* what) {
    if (!log) return;
    const double bound = open.empty() ? incumbent_energy : std::min(open_bound(), incumbent_energy);
    const double gap = (std::isfinite(incumbent_energy) && std::isfinite(bound) && incumbent_energy != 0)
                           ? (incumbent_energy - bound) / std::abs(incumbent_energy) : kInf;
    char buf[256];
    std::snprintf(buf, sizeof buf, "bnb%s: nodes %ld, open %zu, incumbent %s, bound %s, gap %s, %.1f s", what, nodes,
                  open.size(), format_value(incumbent_energy).c_str(), format_value(bound).c_str(),
                  std::isfinite(gap) ? (format_value(100 * gap) + "%").c_str() : "inf", elapsed());
    log(buf);
  };
  double next_log = 5.0;

  while (!open.empty()) {
    if (stop != Stop::None) break;
    if (interrupt_requested()) { stop = Stop::Interrupted; break; }
    if (out_of_time()) { stop = Stop::TimeLimit; break; }
    if (options.node_limit > 0 && nodes >= options.node_limit) { stop = Stop::NodeLimit; break; }
    if (elapsed() >= next_log) {
      progress("");
      next_log = elapsed() + 5.0;
    }

    Node node = pop_node();
    if (node.bound >= incumbent_energy) {  // pruned on the parent's relaxation value
      ++pruned;
      continue;
    }
    const int d = static_cast<int>(node.prefix.size());

    if (d >= n - 1) {  // leaf: the completion is unique
      std::vector<int> order = node.prefix;
      for (int j = 0; j < n; ++j)
        if (std::find(order.begin(), order.end(), j) == order.end()) order.push_back(j);
      const std::vector<int> ids = ids_of(order);
      try_order(ids);
      if (!solved.count(ids)) {  // cut short: the leaf stays open
        open.push_back(std::move(node));
        break;
      }
      ++nodes;
      continue;
    }

    // --- the node's relaxation
    relax.set_fixings(fixings_of(node.prefix));
    NlpPoint start;
    if (node.start) {
      start.x = *node.start;
      for (const AssignmentFixing& f : relax.fixings()) start.x[relax.b_index(f.visit, f.waypoint)] = f.value;
    } else {
      std::vector<int> order = node.prefix;
      for (int j = 0; j < n; ++j)
        if (std::find(order.begin(), order.end(), j) == order.end()) order.push_back(j);
      start.x = relax.initial_point_for_order(ids_of(order), AssignmentStart::Uniform);
    }
    NlpOptions nlp;
    if (deadline > 0) nlp.time_limit_s = std::max(1e-3, deadline - monotonic_seconds());
    const NlpSummary s = solve_nlp(relax, nlp, &start);
    ++nlp_solves;
    if (s.status == Status::Interrupted || (s.status == Status::TimeLimit && out_of_time())) {
      stop = s.status == Status::Interrupted ? Stop::Interrupted : Stop::TimeLimit;
      open.push_back(std::move(node));  // not processed: stays open with its bound
      break;
    }
    ++nodes;

    std::vector<double> weights(n, 0.0);  // b_{d, j}, to order the children
    double value = node.bound;
    std::shared_ptr<const std::vector<double>> child_start = node.start;
    if (has_solution(s.status)) {
      value = std::max(s.objective, node.bound);
      const std::vector<double>& x = s.solution.x;
      const Eigen::MatrixXd b = relax.assignment(x.data());
      for (int j = 0; j < n; ++j) weights[j] = b(d, j);
      if (relax.is_integral(x.data())) {
        // The relaxation's solution is an order: solve it as such and fathom the node
        // (a local solve: "pseudo-optimal", not a proof that the subtree holds nothing better).
        if (const auto order = relax.order(x.data())) {
          try_order(*order);
          continue;
        }
      }
      try_order(ids_of(round_order(node.prefix, x)));
      child_start = std::make_shared<const std::vector<double>>(x);
    } else {
      // A failed local solve bounds nothing: branch with the parent's bound, not fathom
      // (a subtree is never discarded on a failure).
      ++relaxation_failures;
    }
    // Non-convex relaxation: a local optimum of it is not a lower bound of the subtree,
    // so this pruning is a heuristic ("pseudo-optimal" answers, formulation.md section 4).
    if (value >= incumbent_energy) {
      ++pruned;
      continue;
    }
    // Children: visit d fixed to each unused waypoint; depth first takes the last pushed,
    // so push in increasing b_{d, j} to explore the relaxation's favourite first.
    std::vector<int> unused;
    for (int j = 0; j < n; ++j)
      if (std::find(node.prefix.begin(), node.prefix.end(), j) == node.prefix.end()) unused.push_back(j);
    std::stable_sort(unused.begin(), unused.end(), [&](int a, int c) { return weights[a] < weights[c]; });
    for (int j : unused) {
      Node child{node.prefix, value, child_start, seq++};
      child.prefix.push_back(j);
      open.push_back(std::move(child));
    }
  }

  const bool exhausted = open.empty() && stop == Stop::None;
  const double best_bound = exhausted ? incumbent_energy : std::min(open_bound(), incumbent_energy);
  const double gap = (std::isfinite(incumbent_energy) && std::isfinite(best_bound) && incumbent_energy != 0)
                         ? (incumbent_energy - best_bound) / std::abs(incumbent_energy) : kInf;
  const char* termination = exhausted                     ? "tree exhausted"
                            : stop == Stop::TimeLimit     ? "time limit"
                            : stop == Stop::NodeLimit     ? "node limit"
                            : stop == Stop::Interrupted   ? "interrupted"
                                                          : "tree exhausted";
  progress(" done");

  Result result;
  if (have_incumbent) {
    result = std::move(incumbent);
  } else {
    result.instance = instance;
    result.status = stop == Stop::TimeLimit     ? Status::TimeLimit
                    : stop == Stop::Interrupted ? Status::Interrupted
                    : stop == Stop::NodeLimit   ? Status::NotRun
                                                : Status::NumericalFailure;
  }
  result.method = "bnb";
  result.wall_time_s = elapsed();
  result.nlp_solves = static_cast<int>(nlp_solves);
  result.extra["nodes"] = nodes;
  result.extra["open_nodes"] = open.size();
  result.extra["pruned_nodes"] = pruned;
  result.extra["relaxation_failures"] = relaxation_failures;
  result.extra["orders_solved"] = solved.size();
  result.extra["best_bound"] = finite_or_null(best_bound);
  result.extra["gap"] = finite_or_null(gap);
  result.extra["termination"] = termination;
  result.extra["incumbent_history"] = history;
  result.extra["bound_note"] =
      "best_bound and gap are values of a non-convex relaxation solved locally, not certificates";
  result.extra["options"] = {{"segments", options.setup.segments},
                             {"min_phase_duration", options.setup.min_phase_duration},
                             {"time_limit_s", options.time_limit_s},
                             {"node_limit", options.node_limit},
                             {"node_selection", options.node_selection ==
                                                        BranchAndBoundOptions::NodeSelection::BestBound
                                                    ? "best bound" : "depth first"}};
  return result;
}

}  // namespace multigoal
