#include "branch_and_bound.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "assignment_state.hpp"
#include "local_search.hpp"
#include "restriction_bound.hpp"
#include "shared_incumbent.hpp"
#include "subset_bound.hpp"
#include "tree_size_estimate.hpp"
#include "fixed_order_solver.hpp"
#include "nlp_solve.hpp"
#include "number_format.hpp"
#include "robot_model.hpp"
#include "transcription.hpp"
#include "task_runner.hpp"
#include "worker_pool.hpp"

namespace multigoal {

using Options = BranchAndBoundOptions;

const char* to_string(Options::Branching b) {
  return b == Options::Branching::NextVisit ? "next-visit" : "most-fractional";
}
const char* to_string(Options::NodeSelection s) {
  switch (s) {
    case Options::NodeSelection::DepthFirst: return "depth-first";
    case Options::NodeSelection::BestBound: return "best-bound";
    case Options::NodeSelection::Dive: return "dive";
  }
  return "?";
}
const char* to_string(Options::IncumbentSource s) {
  switch (s) {
    case Options::IncumbentSource::None: return "none";
    case Options::IncumbentSource::RootSearch: return "root-search";
    case Options::IncumbentSource::Multistart: return "multistart";
  }
  return "?";
}
const char* to_string(Options::Bound b) { return b == Options::Bound::Subset ? "subset" : "relaxation"; }

const OptionTable<BranchAndBoundOptions>& branch_and_bound_option_table() {
  using namespace option_range;
  using B = Options::Branching;
  using N = Options::NodeSelection;
  using I = Options::IncumbentSource;
  using Bd = Options::Bound;
  static const OptionTable<Options> table =
      OptionTable<Options>()
          .nested(&Options::setup, relaxation_setup_option_table(), "")
          .nested(&Options::mesh, mesh_option_table(), "mesh")
          .choice("bound", "--bound", &Options::bound,
                  {{to_string(Bd::Subset), Bd::Subset}, {to_string(Bd::Relaxation), Bd::Relaxation}},
                  "subset (every order of --subset-size remaining waypoints after the node's prefix; next-visit "
                  "branching) or relaxation (the continuous assignment relaxation, solved locally: not a bound)")
          .number("subset_size", "--subset-size", &Options::subset_size, closed(1, 7),
                  "Remaining waypoints in the subset bound (its k! orders are solved per node)")
          .number("root_subset_size", "--root-subset-size", &Options::root_subset_size, closed(0, 7),
                  "k of the subset bound at the root, where its k! solves are paid once (0: --subset-size)")
          .flag("subset_cutoff", "--subset-cutoff,!--subset-full", &Options::subset_cutoff,
                "End a node's subset enumeration at the first order below the pruning level, or solve all k! "
                "(--subset-full, default: the least value, which also bounds the children)")
          .number("restriction_size", "--restriction-size", &Options::restriction_size, closed(0, 64),
                  "Waypoints of the restricted instance whose tree, searched first, floors every node's bound (0: "
                  "none; fewer than the instance's; chosen from the order found before the tree)")
          .number("restriction_share", "--restriction-share", &Options::restriction_share, closed(0.01, 0.9),
                  "Share of the time left after the root search for the restricted tree")
          .number("prune_tolerance", "--prune-tol", &Options::prune_tolerance, closed(0, 0.5),
                  "Prune a node whose bound is at least incumbent * (1 - this): the largest relative gap left")
          .choice("branching", "--branching", &Options::branching,
                  {{to_string(B::NextVisit), B::NextVisit}, {to_string(B::MostFractional), B::MostFractional}},
                  "next-visit (fix the next visit: nodes are partial orders) or most-fractional (b_kj nearest 0.5)")
          .choice("node_selection", "--node-selection", &Options::node_selection,
                  {{to_string(N::DepthFirst), N::DepthFirst},
                   {to_string(N::BestBound), N::BestBound},
                   {to_string(N::Dive), N::Dive}},
                  "depth-first, best-bound, or dive (favourite child of the last expanded node, else best bound)")
          .choice("incumbent", "--incumbent", &Options::incumbent,
                  {{to_string(I::None), I::None},
                   {to_string(I::RootSearch), I::RootSearch},
                   {to_string(I::Multistart), I::Multistart}},
                  "Before the tree: none, root-search (the order improvement from the root's completion), or "
                  "multistart (the heuristic run first, an outside incumbent); their time counts")
          .number("time_limit_s", "--time-limit", &Options::time_limit_s, at_least(0),
                  "Wall-clock limit for the whole run [s]", "none")
          .number("node_limit", "--node-limit", &Options::node_limit, closed(1, 1e15), "Nodes processed", "none")
          .number("open_limit", "--open-limit", &Options::open_limit, closed(1, 1e9),
                  "Stop once this many nodes are open (the ramp-up that splits a tree into parts)", "none")
          .text("incumbent_file", "--incumbent-file", &Options::incumbent_file,
                "A file of the best order shared with other searches of this tree: read at the start and while "
                "running, written on every better order")
          .number("jobs", "--jobs", &Options::jobs, closed(1, 256), "Worker processes solving relaxations and orders",
                  "number of cores")
          .number("log_interval_s", "--log-interval", &Options::log_interval_s, above(0), "Seconds between progress lines")
          .nested(&Options::multistart, multistart_option_table(), "multistart", FlagFilter::only({"seed"}))
          .nested(&Options::root_search, local_search_option_table(), "root_search",
                  FlagFilter::only({"time_limit_s", "time_per_waypoint_s"}));
  return table;
}

void BranchAndBoundOptions::validate(const Instance& instance) const {
  branch_and_bound_option_table().validate(*this);
  check_min_phase_duration(instance, setup.min_phase_duration);
  if (bound == Bound::Subset && branching != Branching::NextVisit)
    throw InputError("--bound subset needs --branching next-visit (its nodes are partial orders)");
  if (incumbent == IncumbentSource::Multistart) multistart.validate(instance);
  if (incumbent == IncumbentSource::RootSearch) root_search.validate(instance);
  if (restriction_size > 0) {
    if (bound != Bound::Subset) throw InputError("--restriction-size needs --bound subset");
    if (incumbent == IncumbentSource::None)
      throw InputError("--restriction-size needs an incumbent before the tree (the restriction is chosen from its order)");
    if (restriction_size >= static_cast<int>(instance.waypoints.size()))
      throw InputError("--restriction-size " + std::to_string(restriction_size) + ": must be below the instance's " +
                       std::to_string(instance.waypoints.size()) + " waypoints");
  }
  if (!subtrees.empty()) {
    if (bound != Bound::Subset) throw InputError("--subtree needs --bound subset (its nodes are partial orders)");
    std::set<std::vector<int>> seen;
    for (const std::vector<int>& prefix : subtrees) {
      std::set<int> ids;
      for (int id : prefix) {
        bool known = false;
        for (const Waypoint& w : instance.waypoints) known = known || w.id == id;
        if (!known) throw InputError("--subtree " + format_order(prefix) + ": " + std::to_string(id) + " is not a waypoint");
        if (!ids.insert(id).second)
          throw InputError("--subtree " + format_order(prefix) + ": waypoint " + std::to_string(id) + " twice");
      }
      if (prefix.empty()) throw InputError("--subtree: an empty prefix (the whole tree: give no --subtree)");
      for (const std::vector<int>& other : seen)
        if (std::equal(other.begin(), other.begin() + std::min(other.size(), prefix.size()), prefix.begin()))
          throw InputError("--subtree " + format_order(prefix) + " and " + format_order(other) +
                           ": one extends the other (their orders would be searched twice)");
      seen.insert(prefix);
    }
  }
}

nlohmann::json BranchAndBoundOptions::to_json() const {
  nlohmann::json j = branch_and_bound_option_table().to_json(*this);
  j["jobs"] = resolve_jobs(jobs);
  if (incumbent != IncumbentSource::Multistart) j.erase("multistart");
  if (incumbent != IncumbentSource::RootSearch) j.erase("root_search");
  if (bound != Bound::Subset) j.erase("subset_size"), j.erase("root_subset_size"), j.erase("subset_cutoff");
  if (restriction_size == 0) j.erase("restriction_share");
  if (!subtrees.empty()) j["subtrees"] = subtrees;
  return j;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// How long in-flight solves may finish after the search stopped: on a time limit every
// NLP has the deadline itself, so this is only the last iteration's overrun.
constexpr double kDrainAfterTimeLimit_s = 2.0;
constexpr double kDrainAfterInterrupt_s = 0.3;
// The energies of a certificate are claimed to this many mesh tolerances: the refinement
// holds each phase's error estimate to the tolerance, and a bound sums several phases.
constexpr double kCertificateEnergyTolerancePerMesh = 10.0;
// Seconds between two reads of the shared incumbent file: a better order elsewhere helps
// only the nodes not yet bounded, so a few seconds late costs little.
constexpr double kSharedIncumbentPoll_s = 2.0;

// What a node's bound is the least of, for the certificate: an enumeration of the
// subset bound (all its orders, or those beginning with `first`). A leaf's own order has
// enumeration kOwnOrder.
struct BoundSource {
  int enumeration = -1;
  int first = -1;  // waypoint id
};
constexpr int kOwnOrder = -2;
constexpr int kRestriction = -3;  // the restriction bound's floor

struct Node {
  AssignmentState state;
  double bound = -kInf;  // the parent's relaxation value (a relaxation value, not a proof)
  std::shared_ptr<const std::vector<double>> start;  // the parent's relaxation solution
  std::shared_ptr<const std::vector<int>> hint;      // subset bound: the parent's completion (ids)
  long seq = 0;          // creation order, for tie-breaking
  BoundSource source;    // subset bound: what `bound` rests on
  // Its weight in the tree-size estimate (TreeSizeEstimate): the chance that a descent
  // from the root choosing children uniformly reaches it.
  double probability = 1.0;
};

struct InFlight {
  bool is_relaxation = false;  // a node's relaxation: the assignment relaxation or the subset bound
  std::optional<Node> node;  // the node of a relaxation or a leaf; none for a rounding
  std::vector<int> ids;      // the order of an order task
  std::string source;        // "leaf", "rounding", "integral relaxation"
};

enum class Stop { None, TimeLimit, NodeLimit, Interrupted };

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], length2 = dx * dx + dy * dy;
  const double t = length2 > 0 ? std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

// The waypoint indices of a state's visits: assigned ones as fixed, the others filled
// with the unused waypoints in ascending order (the relaxation's trajectory guess).
std::vector<int> completed_order(const AssignmentState& state) {
  const int n = state.size();
  std::vector<int> order(n, -1);
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if ((order[k] = state.assigned(k)) >= 0) used[order[k]] = true;
  int next = 0;
  for (int k = 0; k < n; ++k) {
    if (order[k] >= 0) continue;
    while (used[next]) ++next;
    order[k] = next;
    used[next] = true;
  }
  return order;
}

// Roundings of a relaxation solution into an order (waypoint indices) that keeps the
// node's fixed visits. Greedy: each open visit takes the free waypoint with the largest
// b. Proximity: the free waypoints in the order in which the relaxation's motion passes
// closest to them; the relaxation's b may be spread thin while its motion already sweeps
// past the waypoints in a sensible order.
std::vector<int> greedy_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                 const std::vector<double>& x) {
  const int n = relax.num_waypoints();
  const Eigen::MatrixXd b = relax.assignment(x.data());
  std::vector<int> order(n, -1);
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if ((order[k] = state.assigned(k)) >= 0) used[order[k]] = true;
  for (int k = 0; k < n; ++k) {
    if (order[k] >= 0) continue;
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!used[j] && (best < 0 || b(k, j) > b(k, best))) best = j;
    order[k] = best;
    used[best] = true;
  }
  return order;
}

std::vector<int> proximity_rounding(const AssignmentRelaxation& relax, const AssignmentState& state,
                                    const std::vector<double>& x) {
  constexpr int kSamples = 400;
  const int n = relax.num_waypoints();
  const FixedOrderTranscription& transcription = relax.transcription();
  const SampledTrajectory motion = transcription.sample(x.data(), kSamples);
  const RobotModel robot(transcription.setup().robot);
  std::vector<Vec2> tip(motion.size());
  for (std::size_t i = 0; i < motion.size(); ++i) tip[i] = robot.forward_kinematics({motion.q1[i], motion.q2[i]});
  const std::vector<Vec2>& points = transcription.setup().visit_points;  // placeholder order: point j is waypoint j
  std::vector<std::pair<double, int>> free_by_time;
  std::vector<bool> used(n, false);
  for (int k = 0; k < n; ++k)
    if (state.assigned(k) >= 0) used[state.assigned(k)] = true;
  for (int j = 0; j < n; ++j) {
    if (used[j]) continue;
    std::size_t nearest = 0;
    double best = kInf;
    for (std::size_t i = 0; i < tip.size(); ++i) {
      const double d = std::hypot(tip[i][0] - points[j][0], tip[i][1] - points[j][1]);
      if (d < best) best = d, nearest = i;
    }
    free_by_time.push_back({motion.t[nearest], j});
  }
  std::stable_sort(free_by_time.begin(), free_by_time.end());
  std::vector<int> order(n, -1);
  std::size_t next = 0;
  for (int k = 0; k < n; ++k) order[k] = state.assigned(k) >= 0 ? state.assigned(k) : free_by_time[next++].second;
  return order;
}

// What a worker process does with one task: a node relaxation or an order.
nlohmann::json run_task(const Instance& instance, AssignmentRelaxation& relax, const FixedOrderOptions& fixed,
                        const nlohmann::json& task, const StopToken& stop) {
  const double deadline = task.value("deadline", 0.0);
  if (task.at("kind") == "order") {
    FixedOrderOptions o = fixed;
    if (deadline > 0 && !limit_to_deadline(o, deadline)) return {{"skipped", true}};
    return {{"result", result_to_json(solve_fixed_order(instance, task.at("ids").get<std::vector<int>>(), o, stop))}};
  }
  if (task.at("kind") == "subset") {
    const SubsetBound b = subset_bound(instance, task.at("prefix").get<std::vector<int>>(),
                                       task.at("subset").get<std::vector<int>>(), fixed, deadline,
                                       task.value("cutoff", -kInf), stop);
    nlohmann::json reply = {{"value", finite_or_null(b.value)}, {"valid", b.valid},   {"exact", b.exact},
                            {"best_order", b.best_order},        {"solves", b.solves}, {"failures", b.failures},
                            {"stopped", b.stopped}, {"below_cutoff", b.below_cutoff}};
    reply["infeasible"] = b.infeasible;
    if (b.valid) {
      nlohmann::json orders = nlohmann::json::array();
      for (const auto& [order, energy] : b.energies) orders.push_back({order, finite_or_null(energy)});
      reply["orders"] = std::move(orders);
      // +inf (no feasible order starting there) travels as null.
      nlohmann::json least = nlohmann::json::object();
      for (const auto& [id, v] : b.least_by_first) least[std::to_string(id)] = finite_or_null(v);
      reply["least_by_first"] = least;
    }
    if (b.best) reply["result"] = result_to_json(*b.best);
    return reply;
  }
  const int n = relax.num_waypoints();
  const AssignmentState state = AssignmentState::from_cells(n, task.at("cells").get<std::vector<signed char>>());
  relax.set_fixings(state.fixings());
  NlpPoint start;
  if (task.contains("start") && task["start"].is_array()) {
    start.x = task["start"].get<std::vector<double>>();
    for (const AssignmentFixing& f : relax.fixings()) start.x[relax.b_index(f.visit, f.waypoint)] = f.value;
  } else {
    std::vector<int> ids;
    for (int j : completed_order(state)) ids.push_back(relax.waypoint_id(j));
    start.x = relax.initial_point_for_order(ids, AssignmentStart::Uniform);
  }
  NlpOptions nlp;
  if (deadline > 0) {
    nlp.time_limit_s = deadline - monotonic_seconds();
    if (nlp.time_limit_s <= 0) return {{"skipped", true}};
  }
  const NlpSummary s = solve_nlp(relax, nlp, &start, stop);
  nlohmann::json reply = {{"status", to_string(s.status)}, {"objective", s.objective}, {"iterations", s.iterations}};
  if (has_solution(s.status)) reply["x"] = s.solution.x;
  return reply;
}

}  // namespace

Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log, const StopToken& stop_token,
                            TreeCertificate* certificate) {
  options.validate(instance);
  FixedOrderOptions fixed_options;
  fixed_options.segments = options.setup.segments;
  fixed_options.min_phase_duration = options.setup.min_phase_duration;
  fixed_options.mesh = options.mesh;

  const double t0 = monotonic_seconds();
  const double deadline = options.time_limit_s > 0 ? t0 + options.time_limit_s : 0.0;
  auto elapsed = [&] { return monotonic_seconds() - t0; };
  auto out_of_time = [&] { return deadline > 0 && monotonic_seconds() >= deadline; };
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };

  AssignmentRelaxation relax(instance, options.setup);
  const int n = relax.num_waypoints();
  auto ids_of = [&](const std::vector<int>& indices) {
    std::vector<int> ids;
    for (int j : indices) ids.push_back(relax.waypoint_id(j));
    return ids;
  };

  auto point_of = [&](int j) { return instance.waypoints[instance.index_of(relax.waypoint_id(j))].p; };
  // A next-visit node's fixed first visits and the waypoints not yet visited (indices j).
  auto prefix_and_rest = [&](const AssignmentState& state) {
    std::vector<int> prefix, rest;
    for (int k = 0; k < n && state.assigned(k) >= 0; ++k) prefix.push_back(state.assigned(k));
    for (int j = 0; j < n; ++j)
      if (std::find(prefix.begin(), prefix.end(), j) == prefix.end()) rest.push_back(j);
    return std::pair{prefix, rest};
  };

  // --- incumbent, and every order solved so far (waypoint ids -> energy, inf on failure)
  std::map<std::vector<int>, double> solved;
  Result incumbent;
  bool have_incumbent = false;
  double incumbent_energy = kInf;
  nlohmann::json history = nlohmann::json::array();
  long nlp_solves = 0, nodes = 0, pruned = 0, infeasible = 0, relaxation_failures = 0, exact_nodes = 0,
       below_cutoff = 0;
  double root_bound = -kInf;  // subset bound: the root's, when it was solved whole
  Stop stop = Stop::None;
  // The proof as it grows (subset bound): every valid enumeration, and the tree's leaves.
  std::vector<CertificateEnumeration> enumerations;
  std::vector<CertificateNode> leaves;
  TreeSizeEstimate tree_size;
  long created = 1;  // nodes of the tree so far, the root and every child (pruned or not)
  // A lower energy than the own incumbent that another search wrote to the shared file:
  // it prunes as the incumbent does.
  std::optional<SharedIncumbent> shared;
  auto best_known = [&] { return shared ? std::min(incumbent_energy, shared->energy) : incumbent_energy; };

  auto offer = [&](Result&& r, const std::vector<int>& ids, const std::string& source) {
    // Only an energy on a mesh that met its tolerance may become the incumbent.
    if (!is_accurate(r.status) || r.energy >= incumbent_energy) return;
    incumbent_energy = r.energy;
    incumbent = std::move(r);
    have_incumbent = true;
    history.push_back({{"time_s", elapsed()}, {"energy", incumbent_energy}, {"order", ids}, {"source", source},
                       {"nodes", nodes}});
    char buf[160];
    std::snprintf(buf, sizeof buf, "new incumbent %s (%s) after %ld nodes, %.1f s: ", format_fixed(incumbent_energy).c_str(),
                  source.c_str(), nodes, elapsed());
    say(buf + format_order(ids));
    if (!options.incumbent_file.empty()) {
      try {
        offer_shared_incumbent(options.incumbent_file, instance, {ids, incumbent_energy});
      } catch (const InputError& e) {
        say(std::string("cannot share the incumbent: ") + e.what());  // the search goes on without
      }
    }
  };

  if (!options.incumbent_file.empty()) {
    shared = read_shared_incumbent(options.incumbent_file, instance);
    FixedOrderOptions o = fixed_options;
    if (shared && (deadline <= 0 || limit_to_deadline(o, deadline))) {
      say("incumbent file: " + format_fixed(shared->energy) + ", order " + format_order(shared->order));
      Result r = solve_fixed_order(instance, shared->order, o, stop_token);
      ++nlp_solves;
      solved[shared->order] = has_solution(r.status) ? r.energy : kInf;
      offer(std::move(r), shared->order, "incumbent file");
    }
    if (stop_token.stop_requested()) stop = Stop::Interrupted;
  }
  double next_shared_look = 0.0;
  auto look_at_shared = [&] {
    if (options.incumbent_file.empty() || elapsed() < next_shared_look) return;
    next_shared_look = elapsed() + kSharedIncumbentPoll_s;
    try {
      std::optional<SharedIncumbent> s = read_shared_incumbent(options.incumbent_file, instance);
      if (s && s->energy < best_known()) {
        shared = std::move(s);
        say("incumbent file: " + format_fixed(shared->energy) + " from another search, order " +
            format_order(shared->order));
      }
    } catch (const InputError& e) {
      say(std::string("incumbent file unreadable, ignored: ") + e.what());
    }
  };

  if (options.incumbent == Options::IncumbentSource::Multistart && stop == Stop::None) {
    MultistartOptions mo = options.multistart;
    mo.jobs = options.jobs;
    mo.solve.segments = options.setup.segments;
    mo.solve.min_phase_duration = options.setup.min_phase_duration;
    mo.solve.mesh = options.mesh;
    if (deadline > 0) mo.time_limit_s = mo.time_limit_s > 0 ? std::min(mo.time_limit_s, options.time_limit_s) : options.time_limit_s;
    say("running the multi-start heuristic for a first incumbent");
    Result h = run_multistart(instance, mo, [&](const std::string& line) { say("multistart: " + line); }, stop_token);
    nlp_solves += h.nlp_solves;
    for (const auto& c : h.extra.value("candidates", nlohmann::json::array()))
      if (c["energy"].is_number()) solved[c["order"].get<std::vector<int>>()] = c["energy"].get<double>();
    const std::vector<int> ids = h.order;
    offer(std::move(h), ids, "multistart");
    if (stop_token.stop_requested()) stop = Stop::Interrupted;
  }

  if (options.incumbent == Options::IncumbentSource::RootSearch && stop == Stop::None &&
      !stop_token.stop_requested()) {
    // The root's partial order is empty; its completion inserts every waypoint, the
    // farthest from the start-goal segment first, where it lengthens the path least.
    std::vector<int> by_distance;
    for (const Waypoint& w : instance.waypoints) by_distance.push_back(w.id);
    auto off_segment = [&](int id) {
      return distance_to_segment(instance.waypoints[instance.index_of(id)].p, instance.start, instance.goal);
    };
    std::stable_sort(by_distance.begin(), by_distance.end(),
                     [&](int a, int b) { return off_segment(a) > off_segment(b); });
    const std::vector<int> completion = complete_by_insertion(instance, {}, 0, by_distance);
    FixedOrderOptions o = fixed_options;
    if (deadline <= 0 || limit_to_deadline(o, deadline)) {
      say("root search: from the root's completion " + format_order(completion));
      Result first = solve_fixed_order(instance, completion, o, stop_token);
      ++nlp_solves;
      solved[completion] = has_solution(first.status) ? first.energy : kInf;
      LocalSearchOptions ls = options.root_search;
      ls.jobs = options.jobs;
      ls.solve = fixed_options;
      // At most half of the run: the tree needs the incumbent early, and time to prune.
      const double ls_deadline = deadline > 0 ? t0 + 0.5 * options.time_limit_s : 0.0;
      Result improved = improve_multistart(
          instance, first, ls, [&](const std::string& line) { say("root search: " + line); }, ls_deadline, stop_token);
      nlp_solves += improved.nlp_solves - first.nlp_solves;
      offer(std::move(first), completion, "root completion");
      const std::vector<int> ids = improved.order;
      offer(std::move(improved), ids, "root search");
    }
    if (stop_token.stop_requested()) stop = Stop::Interrupted;
  }

  // --- the restricted tree, whose leaves floor every node's bound
  std::optional<RestrictionBound> restriction;
  nlohmann::json restriction_record;
  if (options.restriction_size > 0 && have_incumbent && stop == Stop::None && !out_of_time()) {
    SurrogateOptions surrogate;
    surrogate.min_phase_duration = options.setup.min_phase_duration;
    const std::vector<int> kept = choose_restriction(instance, incumbent.order, options.restriction_size, surrogate);
    Instance restricted = instance_restricted_to(instance, kept);
    restricted.name = instance.name + " restricted";
    BranchAndBoundOptions ro = options;
    ro.restriction_size = 0;
    ro.incumbent = Options::IncumbentSource::RootSearch;
    ro.log_interval_s = std::max(options.log_interval_s, 30.0);
    if (deadline > 0) ro.time_limit_s = std::max(1.0, options.restriction_share * (deadline - monotonic_seconds()));
    say("restriction: a tree on " + std::to_string(kept.size()) + " of the waypoints (" + format_order(kept) + ")" +
        (deadline > 0 ? " for " + format_number(ro.time_limit_s, 3) + " s" : std::string()));
    TreeCertificate restricted_tree;
    const Result rr = run_branch_and_bound(restricted, ro, [&](const std::string& line) { say("restriction: " + line); },
                                           stop_token, &restricted_tree);
    nlp_solves += rr.nlp_solves;
    restriction.emplace(restricted_tree);
    restriction_record = {{"waypoints", kept},
                          {"search_outcome", rr.search ? to_string(*rr.search) : "-"},
                          {"energy", has_solution(rr.status) ? nlohmann::json(rr.energy) : nlohmann::json(nullptr)},
                          {"bound", finite_or_null(restriction->root())},
                          {"nodes", rr.extra.value("nodes", 0L)},
                          {"wall_time_s", rr.wall_time_s}};
    if (stop_token.stop_requested()) stop = Stop::Interrupted;
  }
  // The restriction's floor for a node of this prefix (waypoint ids), -inf without one.
  auto restriction_floor = [&](const std::vector<int>& prefix) { return restriction ? restriction->at(prefix) : -kInf; };

  // --- the search
  std::vector<Node> open;
  long seq = 0;
  if (options.subtrees.empty()) {
    open.push_back(Node{AssignmentState(n), restriction_floor({}), nullptr, nullptr, seq++,
                        BoundSource{restriction ? kRestriction : -1, -1}, 1.0});
  } else {
    // Each part's weight is its share of the parts' orders, so that "closed" reads as the
    // share of this search's own tree.
    std::vector<double> weight;
    for (const std::vector<int>& prefix : options.subtrees) weight.push_back(prefix_probability(prefix.size(), n));
    double total = 0.0;
    for (double w : weight) total += w;
    created = 0;
    for (std::size_t i = 0; i < options.subtrees.size(); ++i) {
      AssignmentState state(n);
      for (std::size_t k = 0; k < options.subtrees[i].size(); ++k)
        state.fix(static_cast<int>(k), relax.waypoint_index(options.subtrees[i][k]), AssignmentState::One);
      const double floor = restriction_floor(options.subtrees[i]);
      open.push_back(Node{std::move(state), floor, nullptr, nullptr, seq++,
                          BoundSource{restriction && std::isfinite(floor) ? kRestriction : -1, -1}, weight[i] / total});
      ++created;
    }
  }
  long prefer_seq = -1;  // dive: the favourite child of the node expanded last

  // Ties and bounds within the tolerance of the incumbent prune (options.prune_tolerance).
  auto prunes = [&](double bound) { return bound >= best_known() * (1.0 - options.prune_tolerance); };
  auto prefix_ids = [&](const AssignmentState& state) {
    std::vector<int> ids;
    for (int k = 0; k < n && state.assigned(k) >= 0; ++k) ids.push_back(relax.waypoint_id(state.assigned(k)));
    return ids;
  };
  // A node the search ends without children: a leaf of the tree and of the certificate.
  auto close = [&](const Node& node, double bound, BoundSource source) {
    tree_size.add_leaf(node.probability);
    if (options.bound == Options::Bound::Subset)
      leaves.push_back(CertificateNode{prefix_ids(node.state), true, bound, source.enumeration, source.first});
  };
  auto pick = [&]() -> Node {
    std::size_t at = open.size() - 1;  // depth first: the last pushed
    if (options.node_selection != Options::NodeSelection::DepthFirst) {
      bool found = false;
      if (options.node_selection == Options::NodeSelection::Dive && prefer_seq >= 0)
        for (std::size_t i = open.size(); i-- > 0;)
          if (open[i].seq == prefer_seq) {
            at = i;
            found = true;
            break;
          }
      prefer_seq = -1;
      if (!found)
        for (std::size_t i = 0; i < open.size(); ++i) {
          const Node &a = open[i], &p = open[at];
          if (a.bound < p.bound || (a.bound == p.bound && a.seq > p.seq)) at = i;
        }
    }
    Node node = std::move(open[at]);
    open.erase(open.begin() + static_cast<std::ptrdiff_t>(at));
    return node;
  };

  std::map<int, InFlight> flight;
  std::set<std::vector<int>> pending_orders;
  auto lowest_open_bound = [&] {
    double b = kInf;
    for (const Node& node : open) b = std::min(b, node.bound);
    for (const auto& [ticket, f] : flight)
      if (f.node) b = std::min(b, f.node->bound);
    return b;
  };
  auto progress_line = [&](const char* what) {
    const double best = best_known();
    const double bound = std::min(lowest_open_bound(), best);
    const double gap = (std::isfinite(best) && std::isfinite(bound) && best != 0) ? (best - bound) / std::abs(best) : kInf;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%snodes %ld, open %zu, incumbent %s, best bound %s, gap %s, tree %s closed, %.1f s",
                  what, nodes, open.size() + flight.size(), format_fixed(best).c_str(),
                  format_fixed(bound).c_str(), format_percent(gap).c_str(), format_percent(tree_size.covered()).c_str(),
                  elapsed());
    say(buf);
  };

  const int workers = resolve_jobs(options.jobs);
  WorkerPool pool(workers, [&](const nlohmann::json& task) { return run_task(instance, relax, fixed_options, task, stop_token); });
  TaskRunner runner(pool);
  // A worker overrunning the deadline by this much is killed (Ipopt checks its limit
  // once per iteration; a hung solve must not hold the run).
  const double budget = deadline > 0 ? options.time_limit_s + kDrainAfterTimeLimit_s + 1.0 : 0.0;

  auto submit_order = [&](const std::vector<int>& ids, const std::string& source, std::optional<Node> leaf) {
    const int ticket = runner.submit({{"kind", "order"}, {"ids", ids}, {"deadline", deadline}}, budget);
    pending_orders.insert(ids);
    flight[ticket] = InFlight{false, std::move(leaf), ids, source};
  };

  // One open node handed out (the runner keeps `workers` tasks in flight), or pruned, or
  // counted as solved; false when none may go now (none open, or the node limit).
  auto dispatch_one = [&]() {
    if (open.empty()) return false;
    long relaxations_in_flight = 0;
    for (const auto& [ticket, f] : flight) relaxations_in_flight += f.node.has_value();
    if (options.node_limit > 0 && nodes + relaxations_in_flight >= options.node_limit) return false;
    if (options.open_limit > 0 && static_cast<long>(open.size()) + relaxations_in_flight >= options.open_limit)
      return false;
    Node node = pick();
    if (prunes(node.bound)) {  // pruned on the parent's bound
      ++pruned;
      close(node, node.bound, node.source);
      return true;
    }
    if (const auto perm = node.state.permutation()) {  // a leaf: its order is complete
      const std::vector<int> ids = ids_of(*perm);
      if (solved.count(ids) || pending_orders.count(ids)) {  // already solved as a rounding
        ++nodes;
        close(node, kInf, {kOwnOrder, -1});  // its bound is its order's energy, known at the end
        return true;
      }
      submit_order(ids, "leaf", std::move(node));
      return true;
    }
    if (options.bound == Options::Bound::Subset) {
      const auto [prefix, remaining] = prefix_and_rest(node.state);
      const Vec2 from = prefix.empty() ? instance.start : point_of(prefix.back());
      const int k = prefix.empty() && options.root_subset_size > 0 ? options.root_subset_size : options.subset_size;
      std::vector<int> subset = choose_subset(instance, from, ids_of(remaining), k);
      if (node.hint) {  // first the subset's order in the parent's completion: likely the least
        auto at = [&](int id) { return std::find(node.hint->begin(), node.hint->end(), id) - node.hint->begin(); };
        std::stable_sort(subset.begin(), subset.end(), [&](int a, int b) { return at(a) < at(b); });
      }
      nlohmann::json task = {{"kind", "subset"}, {"prefix", ids_of(prefix)}, {"subset", subset}, {"deadline", deadline}};
      const double level = best_known() * (1.0 - options.prune_tolerance);
      if (options.subset_cutoff) task["cutoff"] = std::isfinite(level) ? level : std::numeric_limits<double>::max();
      const int ticket = runner.submit(std::move(task), budget);
      flight[ticket] = InFlight{true, std::move(node), {}, ""};
      return true;
    }
    nlohmann::json task = {{"kind", "relaxation"}, {"cells", node.state.cells()}, {"deadline", deadline}};
    if (node.start) task["start"] = *node.start;
    const int ticket = runner.submit(std::move(task), budget);
    flight[ticket] = InFlight{true, std::move(node), {}, ""};
    return true;
  };
  // A stop noticed while handling an outcome ends the run as the runner's own stops do.
  auto stop_as = [&](Stop why) {
    if (stop == Stop::None) stop = why;
    runner.stop(stop == Stop::Interrupted ? RunEnd::Interrupt : RunEnd::Deadline);
  };

  // Children of an expanded node, pushed so that depth-first pops the favourite first.
  // Next-visit preferences: `preference` (by waypoint index, higher first) when given,
  // else the relaxation's b of the next visit, else the lower index.
  // `value` rests on `source`; `child_bound` (by waypoint index) on `child_enumeration`
  // with the child's waypoint first.
  auto branch = [&](const Node& node, double value, const std::shared_ptr<const std::vector<double>>& x,
                    const std::vector<double>* preference = nullptr,
                    const std::shared_ptr<const std::vector<int>>& hint = nullptr,
                    const std::vector<double>* child_bound = nullptr, BoundSource source = {},
                    int child_enumeration = -1) {
    struct Child {
      double preference;
      AssignmentState state;
      double bound;
      BoundSource source;
    };
    std::vector<Child> children;
    if (options.branching == Options::Branching::NextVisit) {
      const int k = node.state.first_open_visit();
      for (int j = 0; j < n; ++j) {
        if (node.state.cell(k, j) != AssignmentState::Free) continue;
        AssignmentState child = node.state;
        if (!child.fix(k, j, AssignmentState::One)) {
          ++infeasible;
          continue;
        }
        const bool own_first = child_bound && (*child_bound)[j] > value;
        children.push_back({preference ? (*preference)[j] : x ? (*x)[relax.b_index(k, j)] : -j, std::move(child),
                            own_first ? (*child_bound)[j] : value,
                            own_first ? BoundSource{child_enumeration, relax.waypoint_id(j)} : source});
      }
    } else {
      int bk = -1, bj = -1;
      double best_distance = kInf, value_kj = 0.5;
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j) {
          if (node.state.cell(k, j) != AssignmentState::Free) continue;
          const double v = x ? (*x)[relax.b_index(k, j)] : 0.5;
          if (std::abs(v - 0.5) < best_distance) {
            best_distance = std::abs(v - 0.5);
            bk = k, bj = j, value_kj = v;
          }
        }
      for (auto cell : {AssignmentState::Zero, AssignmentState::One}) {
        AssignmentState child = node.state;
        if (!child.fix(bk, bj, cell)) {
          ++infeasible;
          continue;
        }
        children.push_back({cell == AssignmentState::One ? value_kj : 1 - value_kj, std::move(child), value, source});
      }
    }
    std::stable_sort(children.begin(), children.end(),
                     [](const Child& a, const Child& b) { return a.preference < b.preference; });
    const double probability = child_probability(node.probability, std::max<int>(1, children.size()));
    const long open_before = static_cast<long>(open.size());
    for (Child& c : children) {
      ++created;
      Node child{std::move(c.state), c.bound, x, hint, seq++, c.source, probability};
      if (restriction) {
        const double floor = restriction_floor(prefix_ids(child.state));
        if (floor > child.bound) child.bound = floor, child.source = {kRestriction, -1};
      }
      if (prunes(child.bound)) {  // its bound came with the parent's
        ++pruned;
        close(child, child.bound, child.source);
        continue;
      }
      open.push_back(std::move(child));
    }
    if (static_cast<long>(open.size()) > open_before) prefer_seq = open.back().seq;
    if (children.empty()) close(node, kInf, source);  // no child possible: nothing below it
  };

  // A subset bound's outcome (subset_bound.hpp): an exact node is fathomed, a bound at
  // the incumbent prunes, otherwise the node's best subset order is completed into an
  // incumbent candidate and its children prefer the waypoints in that order.
  auto handle_subset = [&](Node&& node, WorkerPool::Outcome& o) {
    if (!o.ok) {  // the worker died or overran: nothing bounded, branch on the parent's bound
      ++nodes;
      ++relaxation_failures;
      branch(node, node.bound, nullptr, nullptr, nullptr, nullptr, node.source);
      return;
    }
    const nlohmann::json& reply = o.reply;
    nlp_solves += reply.at("solves").get<long>();
    if (reply.contains("result")) {
      Result r = result_from_json(reply.at("result"));
      const std::vector<int> ids = r.order;
      solved[ids] = r.energy;
      offer(std::move(r), ids, "exact node");
    }
    if (reply.at("stopped").get<bool>()) {  // cut short: not a bound; stays open
      open.push_back(std::move(node));
      stop_as(out_of_time() ? Stop::TimeLimit : Stop::Interrupted);
      return;
    }
    ++nodes;
    const bool valid = reply.at("valid").get<bool>();
    // A valid bound without a value: every order of the subset infeasible, +inf.
    const double reply_value = reply.at("value").is_null() ? kInf : reply.at("value").get<double>();
    if (node.state.num_assigned() == 0 && valid) root_bound = reply_value;
    int enumeration = -1;
    if (valid) {
      CertificateEnumeration e;
      e.prefix = prefix_ids(node.state);
      for (const nlohmann::json& item : reply.at("orders")) {
        e.orders.emplace_back(item[0].get<std::vector<int>>(), item[1].is_null() ? kInf : item[1].get<double>());
        if (e.subset.empty()) e.subset = e.orders.back().first;
      }
      std::sort(e.subset.begin(), e.subset.end());
      enumeration = static_cast<int>(enumerations.size());
      enumerations.push_back(std::move(e));
    }
    if (valid && reply.at("exact").get<bool>()) {  // every completion solved
      ++exact_nodes;
      close(node, reply_value, {enumeration, -1});
      return;
    }
    double value = node.bound;
    BoundSource source = node.source;
    if (valid) {
      if (reply_value > value) value = reply_value, source = {enumeration, -1};
    } else if (reply.at("below_cutoff").get<bool>()) {
      ++below_cutoff;  // cannot be pruned: branched on the parent's bound
    } else {
      ++relaxation_failures;  // an order of the subset failed: its minimum bounds nothing
    }
    if (prunes(value)) {
      ++pruned;
      close(node, value, source);
      return;
    }
    const std::vector<int> best_order = reply.at("best_order").get<std::vector<int>>();
    if (best_order.empty()) {
      branch(node, value, nullptr, nullptr, nullptr, nullptr, source);
      return;
    }
    const auto [prefix, rest] = prefix_and_rest(node.state);
    std::vector<int> missing;
    for (int j : rest) {
      const int id = relax.waypoint_id(j);
      if (std::find(best_order.begin(), best_order.end(), id) == best_order.end()) missing.push_back(id);
    }
    const std::vector<int> completion =
        complete_by_insertion(instance, best_order, static_cast<int>(prefix.size()), missing);
    if (!solved.count(completion) && !pending_orders.count(completion))
      submit_order(completion, "completion", std::nullopt);
    std::vector<double> preference(n, -kInf), child_bound(n, -kInf);
    for (std::size_t i = 0; i < completion.size(); ++i)
      preference[relax.waypoint_index(completion[i])] = -static_cast<double>(i);
    if (reply.contains("least_by_first"))
      for (const auto& [id, least] : reply["least_by_first"].items())
        child_bound[relax.waypoint_index(std::stoi(id))] = least.is_null() ? kInf : least.get<double>();
    branch(node, value, nullptr, &preference, std::make_shared<const std::vector<int>>(completion), &child_bound,
           source, enumeration);
  };

  auto handle = [&](WorkerPool::Outcome&& o) {
    auto it = flight.find(o.ticket);
    if (it == flight.end()) return;
    InFlight f = std::move(it->second);
    flight.erase(it);
    if (!f.is_relaxation) pending_orders.erase(f.ids);
    const bool skipped = o.ok && o.reply.contains("skipped");
    if (skipped || (!o.ok && stop != Stop::None)) {  // not run: the deadline had passed, or killed on stopping
      if (f.node) open.push_back(std::move(*f.node));
      if (skipped) stop_as(Stop::TimeLimit);
      return;
    }
    if (!f.is_relaxation) {
      Result r;
      if (o.ok) {
        r = result_from_json(o.reply.at("result"));
        ++nlp_solves;
        if (r.status == Status::Interrupted || (r.status == Status::TimeLimit && out_of_time())) {
          if (f.node) open.push_back(std::move(*f.node));  // cut short: not an answer for this order
          stop_as(r.status == Status::Interrupted ? Stop::Interrupted : Stop::TimeLimit);
          return;
        }
      } else {
        r.status = Status::NumericalFailure;  // the worker died or overran: a failed order
      }
      solved[f.ids] = has_solution(r.status) ? r.energy : kInf;
      if (f.node) ++nodes, close(*f.node, kInf, {kOwnOrder, -1});
      offer(std::move(r), f.ids, f.source);
      return;
    }

    Node node = std::move(*f.node);
    if (options.bound == Options::Bound::Subset) {
      handle_subset(std::move(node), o);
      return;
    }
    NlpSummary s;
    if (o.ok) {
      s.status = status_from_string(o.reply.at("status").get<std::string>());
      s.objective = o.reply.value("objective", 0.0);
      ++nlp_solves;
      if (s.status == Status::Interrupted || (s.status == Status::TimeLimit && out_of_time())) {
        open.push_back(std::move(node));  // not processed: stays open with its bound
        stop_as(s.status == Status::Interrupted ? Stop::Interrupted : Stop::TimeLimit);
        return;
      }
    } else {
      s.status = Status::NumericalFailure;
    }
    ++nodes;
    double value = node.bound;
    std::shared_ptr<const std::vector<double>> child_start = node.start;
    if (has_solution(s.status) && o.reply.contains("x")) {
      value = std::max(s.objective, node.bound);
      auto x = std::make_shared<const std::vector<double>>(o.reply["x"].get<std::vector<double>>());
      if (relax.is_integral(x->data())) {
        // The relaxation's solution is an order: solve it as such and fathom the node
        // (a local solve: "pseudo-optimal", not a proof that the subtree holds nothing better).
        if (const auto order = relax.order(x->data())) {
          if (!solved.count(*order) && !pending_orders.count(*order)) submit_order(*order, "integral relaxation", std::nullopt);
          close(node, value, {});
          return;
        }
      }
      for (const std::vector<int>& order : {greedy_rounding(relax, node.state, *x), proximity_rounding(relax, node.state, *x)}) {
        const std::vector<int> ids = ids_of(order);
        if (!solved.count(ids) && !pending_orders.count(ids)) submit_order(ids, "rounding", std::nullopt);
      }
      child_start = std::move(x);
    } else {
      // A failed local solve bounds nothing: branch with the parent's bound (a subtree is
      // never discarded on a failure).
      ++relaxation_failures;
    }
    // Non-convex relaxation: a local optimum of it is not a lower bound of the subtree,
    // so this pruning is a heuristic ("pseudo-optimal" answers, README, Formulation 4).
    if (prunes(value)) {
      ++pruned;
      close(node, value, {});
      return;
    }
    branch(node, value, child_start);
  };

  double next_log = elapsed() + options.log_interval_s;
  if (stop == Stop::None) {
    progress_line("start: ");
    // On a stop the running solves may end (they have the deadline themselves) and what
    // they found is kept; unfinished nodes go back among the open ones for the bound.
    RunLimits limits;
    limits.stop = &stop_token;
    limits.deadline = deadline;
    limits.grace_s = kDrainAfterTimeLimit_s;
    limits.interrupt_grace_s = kDrainAfterInterrupt_s;
    limits.max_in_flight = workers;
    RunHooks hooks;
    hooks.refill = dispatch_one;
    hooks.on_outcome = [&](WorkerPool::Outcome& o) { handle(std::move(o)); };
    hooks.on_stop = [&](RunEnd why) {
      if (stop == Stop::None) stop = why == RunEnd::Interrupt ? Stop::Interrupted : Stop::TimeLimit;
    };
    hooks.tick = [&] {
      look_at_shared();
      if (stop == Stop::None && elapsed() >= next_log) {
        progress_line("");
        next_log = elapsed() + options.log_interval_s;
      }
    };
    runner.run(limits, hooks);
    // Nothing in flight and nodes still open: the node limit held them back.
    if (stop == Stop::None && !open.empty() && options.node_limit > 0 && nodes >= options.node_limit)
      stop = Stop::NodeLimit;
    if (stop == Stop::None && options.open_limit > 0 && static_cast<long>(open.size()) >= options.open_limit)
      stop = Stop::NodeLimit;
  }
  for (auto& [ticket, f] : flight)
    if (f.node) open.push_back(std::move(*f.node));
  flight.clear();

  next_shared_look = 0.0;  // one last look, whatever the interval
  look_at_shared();
  const bool exhausted = open.empty() && stop == Stop::None;
  const double best = best_known();
  const double best_bound = exhausted ? best : std::min(lowest_open_bound(), best);
  const double gap = (std::isfinite(best) && std::isfinite(best_bound) && best != 0)
                         ? (best - best_bound) / std::abs(best) : kInf;
  const SearchOutcome outcome = exhausted                   ? SearchOutcome::Complete
                                : stop == Stop::TimeLimit   ? SearchOutcome::TimeLimit
                                : stop == Stop::NodeLimit   ? SearchOutcome::NodeLimit
                                : stop == Stop::Interrupted ? SearchOutcome::Interrupted
                                                            : SearchOutcome::Complete;
  progress_line((std::string("done (") + (exhausted ? "tree exhausted" : to_string(outcome)) + "): ").c_str());
  // On an exhausted tree the estimate is its count (the leaves' weights sum to 1).
  const std::optional<double> estimated_nodes = tree_size.nodes(created);
  if (!exhausted) {
    char buf[240];
    if (estimated_nodes)
      std::snprintf(buf, sizeof buf, "tree: %s of it closed (tree weight of %ld leaves); %ld nodes so far of about %.3g, "
                    "about %s at this rate (a low estimate while the open part is the deep one)",
                    format_percent(tree_size.covered()).c_str(), tree_size.leaves(), created, *estimated_nodes,
                    format_duration(*estimated_nodes / created * elapsed()).c_str());
    else
      std::snprintf(buf, sizeof buf, "tree: %ld nodes so far; no leaf closed yet, no estimate of its size", created);
    say(buf);
  }

  if (certificate && options.bound == Options::Bound::Subset) {
    TreeCertificate& c = *certificate;
    c = TreeCertificate{};
    c.instance = instance;
    c.segments = options.setup.segments;
    c.min_phase_duration = options.setup.min_phase_duration;
    c.mesh_tolerance = options.mesh.tolerance;
    c.prune_tolerance = options.prune_tolerance;
    c.energy_tolerance = kCertificateEnergyTolerancePerMesh * options.mesh.tolerance;
    c.subtrees = options.subtrees;
    if (have_incumbent) c.incumbent_order = incumbent.order, c.incumbent_energy = incumbent_energy;
    if (shared && shared->energy < c.incumbent_energy)
      c.incumbent_order = shared->order, c.incumbent_energy = shared->energy;
    c.lower_bound = best_bound;
    c.enumerations = std::move(enumerations);
    c.nodes = std::move(leaves);
    for (CertificateNode& leaf : c.nodes) {
      if (leaf.enumeration != kOwnOrder) continue;
      // A complete order: its bound is its energy, an enumeration of its last visit.
      const auto it = solved.find(leaf.prefix);
      leaf.enumeration = -1;
      if (it == solved.end()) {
        leaf.closed = false, leaf.bound = -kInf;
        continue;
      }
      CertificateEnumeration e;
      e.prefix.assign(leaf.prefix.begin(), leaf.prefix.end() - 1);
      e.subset = {leaf.prefix.back()};
      e.orders.emplace_back(e.subset, it->second);
      leaf.bound = it->second;
      leaf.closed = prunes(leaf.bound);
      leaf.enumeration = static_cast<int>(c.enumerations.size());
      c.enumerations.push_back(std::move(e));
    }
    for (const Node& node : open)
      c.nodes.push_back(CertificateNode{prefix_ids(node.state), false, node.bound, node.source.enumeration,
                                        node.source.first});
  }

  Result result;
  if (have_incumbent) {
    result = std::move(incumbent);
  } else {
    result.instance = instance;
    // A tree exhausted without an incumbent closed every node as infeasible (joint limits).
    result.status = exhausted                   ? Status::Infeasible
                    : stop == Stop::TimeLimit   ? Status::TimeLimit
                    : stop == Stop::Interrupted ? Status::Interrupted
                    : stop == Stop::NodeLimit   ? Status::NotRun
                                                : Status::NumericalFailure;
  }
  result.instance = instance;
  // An outside incumbent makes it another method in every table (as multistart+ls is).
  result.method = options.incumbent == Options::IncumbentSource::Multistart ? "bnb+multistart" : "bnb";
  result.search = outcome;
  result.wall_time_s = elapsed();
  result.nlp_solves = static_cast<int>(nlp_solves);
  result.extra = nlohmann::json::object();  // drop a multistart incumbent's own fields
  result.extra["nodes"] = nodes;
  result.extra["task_failures"] = task_failures_to_json(runner.failures());
  result.extra["open_nodes"] = open.size();
  result.extra["pruned_nodes"] = pruned;
  result.extra["infeasible_nodes"] = infeasible;
  result.extra["relaxation_failures"] = relaxation_failures;
  result.extra["exact_nodes"] = exact_nodes;
  result.extra["nodes_below_cutoff"] = below_cutoff;
  result.extra["orders_solved"] = solved.size();
  result.extra["best_bound"] = finite_or_null(best_bound);
  if (options.bound == Options::Bound::Subset) result.extra["root_bound"] = finite_or_null(root_bound);
  result.extra["gap"] = finite_or_null(gap);
  result.extra["incumbent_history"] = history;
  result.extra["tree_nodes"] = created;
  if (shared && shared->energy < incumbent_energy)
    result.extra["shared_incumbent"] = {{"energy", shared->energy}, {"order", shared->order}};
  if (!restriction_record.is_null()) result.extra["restriction"] = restriction_record;
  result.extra["tree_estimate"] = {
      {"nodes", estimated_nodes ? nlohmann::json(*estimated_nodes) : nlohmann::json(nullptr)},
      {"closed_leaves", tree_size.leaves()},
      {"covered", tree_size.covered()},
      {"projected_time_s", estimated_nodes && created > 0 ? nlohmann::json(*estimated_nodes / created * elapsed())
                                                           : nlohmann::json(nullptr)}};
  result.extra["time_to_incumbent_s"] = history.empty() ? nlohmann::json(nullptr) : history.back()["time_s"];
  result.extra["bound_note"] =
      options.bound == Options::Bound::Subset
          ? "best_bound: the least subset bound of the open nodes (every order of a few remaining waypoints after "
            "the node's prefix, each a fixed-order NLP solved locally on a refined mesh): a bound as far as those "
            "NLPs reach their global optima; a complete search is optimal in that sense"
          : "best_bound and gap are values of a non-convex relaxation solved locally, not certificates: a complete "
            "search is pseudo-optimal";
  result.extra["options"] = options.to_json();
  return result;
}

}  // namespace multigoal
