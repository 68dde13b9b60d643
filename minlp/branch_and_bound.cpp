#include "minlp/branch_and_bound.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "base/infinity.hpp"
#include "base/number_format.hpp"
#include "base/relative_gap.hpp"
#include "collocation/transcription.hpp"
#include "heuristic/local_search.hpp"
#include "minlp/assignment_state.hpp"
#include "minlp/branch_and_bound_worker.hpp"
#include "minlp/relaxation_rounding.hpp"
#include "minlp/restriction_bound.hpp"
#include "minlp/shared_incumbent.hpp"
#include "minlp/subset_bound.hpp"
#include "minlp/tree_size_estimate.hpp"
#include "model/robot_model.hpp"
#include "nlp/nlp_solve.hpp"
#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/solve_task.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

using Options = BranchAndBoundOptions;

namespace {

// The nodes a tree search's result processed; 0 without a report that says.
long nodes_of(const Result& r) {
  const auto* tree = report_as<TreeSearchReport>(r);
  return tree && tree->nodes ? *tree->nodes : 0L;
}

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

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], length2 = dx * dx + dy * dy;
  const double t = length2 > 0 ? std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

// One search: the incumbents before the tree (the shared file, the multi-start or the root
// search), the restricted tree, then the tree itself over worker processes, and what it
// leaves: the certificate and the result.
class BranchAndBoundSearch {
 public:
  BranchAndBoundSearch(const Instance& instance, const BranchAndBoundOptions& options,
                       const std::function<void(const std::string&)>& log, const StopToken& stop_token,
                       TreeCertificate* certificate)
      : instance_(instance),
        options_(options),
        log_(log),
        stop_token_(stop_token),
        certificate_(certificate),
        relax_(instance, options.setup) {
    fixed_options_.segments = options_.setup.segments;
    fixed_options_.min_phase_duration = options_.setup.min_phase_duration;
    fixed_options_.mesh = options_.mesh;
    t0_ = monotonic_seconds();
    deadline_ = options_.time_limit_s > 0 ? t0_ + options_.time_limit_s : 0.0;
    n_ = relax_.num_waypoints();
  }

  Result run() {
    read_incumbent_file();
    multistart_incumbent();
    root_search_incumbent();
    build_restriction();
    seed_open_nodes();
    search();
    return finish();
  }

 private:
  double elapsed() const { return monotonic_seconds() - t0_; }

  bool out_of_time() const { return deadline_ > 0 && monotonic_seconds() >= deadline_; }

  void say(const std::string& line) const {
    if (log_) log_(line);
  }

  std::vector<int> ids_of(const std::vector<int>& indices) const {
    std::vector<int> ids;
    for (int j : indices) ids.push_back(relax_.waypoint_id(j));
    return ids;
  }

  Vec2 point_of(int j) const { return instance_.waypoints[instance_.index_of(relax_.waypoint_id(j))].p; }

  // A next-visit node's fixed first visits and the waypoints not yet visited (indices j).
  std::pair<std::vector<int>, std::vector<int>> prefix_and_rest(const AssignmentState& state) const {
    std::vector<int> prefix, rest;
    for (int k = 0; k < n_ && state.assigned(k) >= 0; ++k) prefix.push_back(state.assigned(k));
    for (int j = 0; j < n_; ++j)
      if (std::find(prefix.begin(), prefix.end(), j) == prefix.end()) rest.push_back(j);
    return std::pair{prefix, rest};
  }

  double best_known() const { return shared_ ? std::min(incumbent_energy_, shared_->energy) : incumbent_energy_; }

  // `final_x`: for a worker's result, its last pass's point, to sample its trajectory from
  // if it is the incumbent at the end; empty for a result solved here, whole already.
  void offer(Result&& r, const std::vector<int>& ids, const std::string& source,
             std::vector<double> final_x = {}) {
    // Only an energy on a mesh that met its tolerance may become the incumbent.
    if (!is_accurate(r.status) || r.energy >= incumbent_energy_) return;
    incumbent_energy_ = r.energy;
    incumbent_ = std::move(r);
    incumbent_final_x_ = std::move(final_x);
    have_incumbent_ = true;
    history_.push_back(IncumbentRecord{elapsed(), incumbent_energy_, ids, source, nodes_});
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "new incumbent %s (%s) after %ld nodes, %.1f s: ", format_fixed(incumbent_energy_).c_str(),
                  source.c_str(), nodes_, elapsed());
    say(buf + format_order(ids));
    if (!options_.incumbent_file.empty()) {
      try {
        offer_shared_incumbent(options_.incumbent_file, instance_, {ids, incumbent_energy_});
      } catch (const InputError& e) {
        say(std::string("cannot share the incumbent: ") + e.what());  // the search goes on without
      }
    }
  }

  void read_incumbent_file() {
    if (!options_.incumbent_file.empty()) {
      shared_ = read_shared_incumbent(options_.incumbent_file, instance_);
      FixedOrderOptions o = fixed_options_;
      if (shared_ && (deadline_ <= 0 || limit_to_deadline(o, deadline_))) {
        say("incumbent file: " + format_fixed(shared_->energy) + ", order " + format_order(shared_->order));
        Result r = solve_fixed_order(instance_, shared_->order, o, stop_token_);
        ++nlp_solves_;
        solved_[shared_->order] = has_solution(r.status) ? r.energy : kInf;
        offer(std::move(r), shared_->order, "incumbent file");
      }
      if (stop_token_.stop_requested()) stop_ = SearchOutcome::Interrupted;
    }
  }

  void look_at_shared() {
    if (options_.incumbent_file.empty() || elapsed() < next_shared_look_) return;
    next_shared_look_ = elapsed() + kSharedIncumbentPoll_s;
    try {
      std::optional<SharedIncumbent> s = read_shared_incumbent(options_.incumbent_file, instance_);
      if (s && s->energy < best_known()) {
        shared_ = std::move(s);
        say("incumbent file: " + format_fixed(shared_->energy) + " from another search, order " +
            format_order(shared_->order));
      }
    } catch (const InputError& e) {
      say(std::string("incumbent file unreadable, ignored: ") + e.what());
    }
  }

  void multistart_incumbent() {
    if (options_.incumbent == Options::IncumbentSource::Multistart && !stop_) {
      MultistartOptions mo = options_.multistart;
      mo.jobs = options_.jobs;
      mo.solve.segments = options_.setup.segments;
      mo.solve.min_phase_duration = options_.setup.min_phase_duration;
      mo.solve.mesh = options_.mesh;
      if (deadline_ > 0)
        mo.time_limit_s =
            mo.time_limit_s > 0 ? std::min(mo.time_limit_s, options_.time_limit_s) : options_.time_limit_s;
      say("running the multi-start heuristic for a first incumbent");
      Result h = run_multistart(
          instance_, mo, [&](const std::string& line) { say("multistart: " + line); }, stop_token_);
      nlp_solves_ += h.nlp_solves;
      if (const auto* starts = report_as<MultistartReport>(h))
        for (const auto& c : starts->candidates)
          if (std::isfinite(c.energy)) solved_[c.order] = c.energy;
      const std::vector<int> ids = h.order;
      offer(std::move(h), ids, "multistart");
      if (stop_token_.stop_requested()) stop_ = SearchOutcome::Interrupted;
    }
  }

  void root_search_incumbent() {
    if (options_.incumbent == Options::IncumbentSource::RootSearch && !stop_ &&
        !stop_token_.stop_requested()) {
      // The root's partial order is empty; its completion inserts every waypoint, the
      // farthest from the start-goal segment first, where it lengthens the path least.
      std::vector<int> by_distance;
      for (const Waypoint& w : instance_.waypoints) by_distance.push_back(w.id);
      auto off_segment = [&](int id) {
        return distance_to_segment(instance_.waypoints[instance_.index_of(id)].p, instance_.start, instance_.goal);
      };
      std::stable_sort(by_distance.begin(), by_distance.end(),
                       [&](int a, int b) { return off_segment(a) > off_segment(b); });
      const std::vector<int> completion = complete_by_insertion(instance_, {}, 0, by_distance);
      FixedOrderOptions o = fixed_options_;
      if (deadline_ <= 0 || limit_to_deadline(o, deadline_)) {
        say("root search: from the root's completion " + format_order(completion));
        Result first = solve_fixed_order(instance_, completion, o, stop_token_);
        ++nlp_solves_;
        solved_[completion] = has_solution(first.status) ? first.energy : kInf;
        LocalSearchOptions ls = options_.root_search;
        ls.jobs = options_.jobs;
        ls.solve = fixed_options_;
        // At most half of the run: the tree needs the incumbent early, and time to prune.
        const double ls_deadline = deadline_ > 0 ? t0_ + 0.5 * options_.time_limit_s : 0.0;
        Result improved = improve_multistart(
            instance_, first, ls, [&](const std::string& line) { say("root search: " + line); }, ls_deadline,
            stop_token_);
        nlp_solves_ += improved.nlp_solves - first.nlp_solves;
        offer(std::move(first), completion, "root completion");
        const std::vector<int> ids = improved.order;
        offer(std::move(improved), ids, "root search");
      }
      if (stop_token_.stop_requested()) stop_ = SearchOutcome::Interrupted;
    }
  }

  // The restricted tree, whose leaves floor every node's bound.
  void build_restriction() {
    if (options_.restriction_size > 0 && have_incumbent_ && !stop_ && !out_of_time()) {
      SurrogateOptions surrogate;
      surrogate.min_phase_duration = options_.setup.min_phase_duration;
      const std::vector<int> kept =
          choose_restriction(instance_, incumbent_.order, options_.restriction_size, surrogate);
      Instance restricted = instance_restricted_to(instance_, kept);
      restricted.name = instance_.name + " restricted";
      BranchAndBoundOptions ro = options_;
      // The next level, by the same ratio; none where that keeps too few to bound anything.
      const int n = static_cast<int>(kept.size());
      const int next = options_.restriction_levels > 1
                           ? static_cast<int>(std::lround(static_cast<double>(n) * n / static_cast<double>(n_)))
                           : 0;
      ro.restriction_size = next >= 3 && next < n ? next : 0;
      ro.restriction_levels = ro.restriction_size > 0 ? options_.restriction_levels - 1 : 1;
      ro.incumbent = Options::IncumbentSource::RootSearch;
      ro.log_interval_s = std::max(options_.log_interval_s, 30.0);
      if (deadline_ > 0)
        ro.time_limit_s = std::max(1.0, options_.restriction_share * (deadline_ - monotonic_seconds()));
      say("restriction: a tree on " + std::to_string(kept.size()) + " of the waypoints (" + format_order(kept) + ")" +
          (deadline_ > 0 ? " for " + format_number(ro.time_limit_s, 3) + " s" : std::string()));
      TreeCertificate restricted_tree;
      const Result rr = run_branch_and_bound(
          restricted, ro, [&](const std::string& line) { say("restriction: " + line); }, stop_token_, &restricted_tree);
      nlp_solves_ += rr.nlp_solves;
      restriction_.emplace(restricted_tree);
      restricted_certificate_ = std::make_shared<const TreeCertificate>(std::move(restricted_tree));
      restriction_record_ = {{"waypoints", kept},
                             {"search_outcome", rr.search ? to_string(*rr.search) : "-"},
                             {"energy", has_solution(rr.status) ? nlohmann::json(rr.energy) : nlohmann::json(nullptr)},
                             {"bound", finite_or_null(restriction_->root())},
                             {"nodes", nodes_of(rr)},
                             {"wall_time_s", rr.wall_time_s}};
      if (const auto* inner = report_as<TreeSearchReport>(rr); inner && inner->bnb && !inner->bnb->restriction.is_null())
        restriction_record_["restriction"] = inner->bnb->restriction;
      if (stop_token_.stop_requested()) stop_ = SearchOutcome::Interrupted;
    }
  }

  // The restriction's floor for a node of this prefix (waypoint ids), -inf without one.
  double restriction_floor(const std::vector<int>& prefix) const {
    return restriction_ ? restriction_->at(prefix) : -kInf;
  }

  // The root, or the given parts of the tree.
  void seed_open_nodes() {
    if (options_.subtrees.empty()) {
      open_.push_back(Node{AssignmentState(n_), restriction_floor({}), nullptr, nullptr, seq_++,
                           BoundSource{restriction_ ? kRestriction : -1, -1}, 1.0});
    } else {
      // Each part's weight is its share of the parts' orders, so that "closed" reads as the
      // share of this search's own tree.
      std::vector<double> weight;
      for (const std::vector<int>& prefix : options_.subtrees) weight.push_back(prefix_probability(prefix.size(), n_));
      double total = 0.0;
      for (double w : weight) total += w;
      created_ = 0;
      for (std::size_t i = 0; i < options_.subtrees.size(); ++i) {
        AssignmentState state(n_);
        for (std::size_t k = 0; k < options_.subtrees[i].size(); ++k)
          state.fix(static_cast<int>(k), relax_.waypoint_index(options_.subtrees[i][k]), AssignmentState::One);
        const double floor = restriction_floor(options_.subtrees[i]);
        open_.push_back(Node{std::move(state), floor, nullptr, nullptr, seq_++,
                             BoundSource{restriction_ && std::isfinite(floor) ? kRestriction : -1, -1},
                             weight[i] / total});
        ++created_;
      }
    }
  }

  // Ties and bounds within the tolerance of the incumbent prune (options.prune_tolerance).
  bool prunes(double bound) const { return bound >= best_known() * (1.0 - options_.prune_tolerance); }

  std::vector<int> prefix_ids(const AssignmentState& state) const {
    std::vector<int> ids;
    for (int k = 0; k < n_ && state.assigned(k) >= 0; ++k) ids.push_back(relax_.waypoint_id(state.assigned(k)));
    return ids;
  }

  // A node the search ends without children: a leaf of the tree and of the certificate.
  void close(const Node& node, double bound, BoundSource source) {
    tree_size_.add_leaf(node.probability);
    if (options_.bound == Options::Bound::Subset)
      leaves_.push_back(CertificateNode{prefix_ids(node.state), true, bound, source.enumeration, source.first});
  }

  Node pick() {
    std::size_t at = open_.size() - 1;  // depth first: the last pushed
    if (options_.node_selection != Options::NodeSelection::DepthFirst) {
      bool found = false;
      if (options_.node_selection == Options::NodeSelection::Dive && prefer_seq_ >= 0)
        for (std::size_t i = open_.size(); i-- > 0;)
          if (open_[i].seq == prefer_seq_) {
            at = i;
            found = true;
            break;
          }
      prefer_seq_ = -1;
      if (!found)
        for (std::size_t i = 0; i < open_.size(); ++i) {
          const Node &a = open_[i], &p = open_[at];
          if (a.bound < p.bound || (a.bound == p.bound && a.seq > p.seq)) at = i;
        }
    }
    Node node = std::move(open_[at]);
    open_.erase(open_.begin() + static_cast<std::ptrdiff_t>(at));
    return node;
  }

  double lowest_open_bound() const {
    double b = kInf;
    for (const Node& node : open_) b = std::min(b, node.bound);
    for (const auto& [ticket, f] : flight_)
      if (f.node) b = std::min(b, f.node->bound);
    return b;
  }

  void progress_line(const char* what) {
    const double best = best_known();
    const double bound = std::min(lowest_open_bound(), best);
    const double gap = relative_gap(best, bound);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%snodes %ld, open %zu, incumbent %s, best bound %s, gap %s, tree %s closed, %.1f s",
                  what, nodes_, open_.size() + flight_.size(), format_fixed(best).c_str(), format_fixed(bound).c_str(),
                  format_percent(gap).c_str(), format_percent(tree_size_.covered()).c_str(), elapsed());
    say(buf);
  }

  void submit_order(const std::vector<int>& ids, const std::string& source, std::optional<Node> leaf) {
    // Only an order that may become the incumbent brings its final point.
    SolveTask task;
    task.order = ids;
    task.deadline = deadline_;
    task.final_x_if_at_most = incumbent_energy_;
    nlohmann::json j = solve_task_to_json(task);
    j["kind"] = "order";
    const int ticket = runner_->submit(std::move(j), budget_);
    pending_orders_.insert(ids);
    flight_[ticket] = InFlight{false, std::move(leaf), ids, source};
  }

  // One open node handed out (the runner keeps `workers` tasks in flight), or pruned, or
  // counted as solved; false when none may go now (none open, or the node limit).
  bool dispatch_one() {
    if (open_.empty()) return false;
    long relaxations_in_flight = 0;
    for (const auto& [ticket, f] : flight_) relaxations_in_flight += f.node.has_value();
    if (options_.node_limit > 0 && nodes_ + relaxations_in_flight >= options_.node_limit) return false;
    if (options_.open_limit > 0 && static_cast<long>(open_.size()) + relaxations_in_flight >= options_.open_limit)
      return false;
    Node node = pick();
    if (prunes(node.bound)) {  // pruned on the parent's bound
      ++pruned_;
      close(node, node.bound, node.source);
      return true;
    }
    if (const auto perm = node.state.permutation()) {  // a leaf: its order is complete
      const std::vector<int> ids = ids_of(*perm);
      if (solved_.count(ids) || pending_orders_.count(ids)) {  // already solved as a rounding
        ++nodes_;
        close(node, kInf, {kOwnOrder, -1});  // its bound is its order's energy, known at the end
        return true;
      }
      submit_order(ids, "leaf", std::move(node));
      return true;
    }
    if (options_.bound == Options::Bound::Subset) {
      const auto [prefix, remaining] = prefix_and_rest(node.state);
      const Vec2 from = prefix.empty() ? instance_.start : point_of(prefix.back());
      const int k = prefix.empty() && options_.root_subset_size > 0 ? options_.root_subset_size : options_.subset_size;
      std::vector<int> subset = choose_subset(instance_, from, ids_of(remaining), k);
      if (node.hint) {  // first the subset's order in the parent's completion: likely the least
        auto at = [&](int id) { return std::find(node.hint->begin(), node.hint->end(), id) - node.hint->begin(); };
        std::stable_sort(subset.begin(), subset.end(), [&](int a, int b) { return at(a) < at(b); });
      }
      nlohmann::json task = {
          {"kind", "subset"}, {"prefix", ids_of(prefix)}, {"subset", subset}, {"deadline", deadline_}};
      const double level = best_known() * (1.0 - options_.prune_tolerance);
      if (options_.subset_cutoff) task["cutoff"] = std::isfinite(level) ? level : std::numeric_limits<double>::max();
      const int ticket = runner_->submit(std::move(task), budget_);
      flight_[ticket] = InFlight{true, std::move(node), {}, ""};
      return true;
    }
    nlohmann::json task = {{"kind", "relaxation"}, {"cells", node.state.cells()}, {"deadline", deadline_}};
    if (node.start) task["start"] = *node.start;
    const int ticket = runner_->submit(std::move(task), budget_);
    flight_[ticket] = InFlight{true, std::move(node), {}, ""};
    return true;
  }

  // A stop noticed while handling an outcome ends the run as the runner's own stops do.
  void stop_as(SearchOutcome why) {
    if (!stop_) stop_ = why;
    runner_->stop(*stop_ == SearchOutcome::Interrupted ? SearchOutcome::Interrupted : SearchOutcome::TimeLimit);
  }

  // Children of an expanded node, pushed so that depth-first pops the favourite first.
  // Next-visit preferences: `preference` (by waypoint index, higher first) when given,
  // else the relaxation's b of the next visit, else the lower index.
  // `value` rests on `source`; `child_bound` (by waypoint index) on `child_enumeration`
  // with the child's waypoint first.
  void branch(const Node& node, double value, const std::shared_ptr<const std::vector<double>>& x,
              const std::vector<double>* preference = nullptr,
              const std::shared_ptr<const std::vector<int>>& hint = nullptr,
              const std::vector<double>* child_bound = nullptr, BoundSource source = {}, int child_enumeration = -1) {
    struct Child {
      double preference;
      AssignmentState state;
      double bound;
      BoundSource source;
    };
    std::vector<Child> children;
    if (options_.branching == Options::Branching::NextVisit) {
      const int k = node.state.first_open_visit();
      for (int j = 0; j < n_; ++j) {
        if (node.state.cell(k, j) != AssignmentState::Free) continue;
        AssignmentState child = node.state;
        if (!child.fix(k, j, AssignmentState::One)) {
          ++infeasible_;
          continue;
        }
        const bool own_first = child_bound && (*child_bound)[j] > value;
        children.push_back({preference ? (*preference)[j]
                            : x        ? (*x)[relax_.b_index(k, j)]
                                       : -j,
                            std::move(child), own_first ? (*child_bound)[j] : value,
                            own_first ? BoundSource{child_enumeration, relax_.waypoint_id(j)} : source});
      }
    } else {
      int bk = -1, bj = -1;
      double best_distance = kInf, value_kj = 0.5;
      for (int k = 0; k < n_; ++k)
        for (int j = 0; j < n_; ++j) {
          if (node.state.cell(k, j) != AssignmentState::Free) continue;
          const double v = x ? (*x)[relax_.b_index(k, j)] : 0.5;
          if (std::abs(v - 0.5) < best_distance) {
            best_distance = std::abs(v - 0.5);
            bk = k, bj = j, value_kj = v;
          }
        }
      for (auto cell : {AssignmentState::Zero, AssignmentState::One}) {
        AssignmentState child = node.state;
        if (!child.fix(bk, bj, cell)) {
          ++infeasible_;
          continue;
        }
        children.push_back({cell == AssignmentState::One ? value_kj : 1 - value_kj, std::move(child), value, source});
      }
    }
    std::stable_sort(children.begin(), children.end(),
                     [](const Child& a, const Child& b) { return a.preference < b.preference; });
    const double probability = child_probability(node.probability, std::max<int>(1, children.size()));
    const long open_before = static_cast<long>(open_.size());
    for (Child& c : children) {
      ++created_;
      Node child{std::move(c.state), c.bound, x, hint, seq_++, c.source, probability};
      if (restriction_) {
        const double floor = restriction_floor(prefix_ids(child.state));
        if (floor > child.bound) child.bound = floor, child.source = {kRestriction, -1};
      }
      if (prunes(child.bound)) {  // its bound came with the parent's
        ++pruned_;
        close(child, child.bound, child.source);
        continue;
      }
      open_.push_back(std::move(child));
    }
    if (static_cast<long>(open_.size()) > open_before) prefer_seq_ = open_.back().seq;
    if (children.empty()) close(node, kInf, source);  // no child possible: nothing below it
  }

  // A subset bound's outcome (subset_bound.hpp): an exact node is fathomed, a bound at
  // the incumbent prunes, otherwise the node's best subset order is completed into an
  // incumbent candidate and its children prefer the waypoints in that order.
  void handle_subset(Node&& node, WorkerPool::Outcome& o) {
    if (!o.ok) {  // the worker died or overran: nothing bounded, branch on the parent's bound
      ++nodes_;
      ++relaxation_failures_;
      branch(node, node.bound, nullptr, nullptr, nullptr, nullptr, node.source);
      return;
    }
    const nlohmann::json& reply = o.reply;
    nlp_solves_ += reply.at("solves").get<long>();
    if (reply.contains("best")) {
      SolveReply best = solve_reply_from_json(reply.at("best"), instance_);
      const std::vector<int> ids = best.result.order;
      solved_[ids] = best.result.energy;
      offer(std::move(best.result), ids, "exact node", std::move(best.final_x));
    }
    if (reply.at("stopped").get<bool>()) {  // cut short: not a bound; stays open
      open_.push_back(std::move(node));
      stop_as(out_of_time() ? SearchOutcome::TimeLimit : SearchOutcome::Interrupted);
      return;
    }
    ++nodes_;
    const bool valid = reply.at("valid").get<bool>();
    // A valid bound without a value: every order of the subset infeasible, +inf.
    const double reply_value = reply.at("value").is_null() ? kInf : reply.at("value").get<double>();
    if (node.state.num_assigned() == 0 && valid) root_bound_ = reply_value;
    int enumeration = -1;
    if (valid) {
      CertificateEnumeration e;
      e.prefix = prefix_ids(node.state);
      for (const nlohmann::json& item : reply.at("orders")) {
        e.orders.emplace_back(item[0].get<std::vector<int>>(), item[1].is_null() ? kInf : item[1].get<double>());
        if (e.subset.empty()) e.subset = e.orders.back().first;
      }
      std::sort(e.subset.begin(), e.subset.end());
      enumeration = static_cast<int>(enumerations_.size());
      enumerations_.push_back(std::move(e));
    }
    if (valid && reply.at("exact").get<bool>()) {  // every completion solved
      ++exact_nodes_;
      close(node, reply_value, {enumeration, -1});
      return;
    }
    double value = node.bound;
    BoundSource source = node.source;
    if (valid) {
      if (reply_value > value) value = reply_value, source = {enumeration, -1};
    } else if (reply.at("below_cutoff").get<bool>()) {
      ++below_cutoff_;  // cannot be pruned: branched on the parent's bound
    } else {
      ++relaxation_failures_;  // an order of the subset failed: its minimum bounds nothing
    }
    if (prunes(value)) {
      ++pruned_;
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
      const int id = relax_.waypoint_id(j);
      if (std::find(best_order.begin(), best_order.end(), id) == best_order.end()) missing.push_back(id);
    }
    const std::vector<int> completion =
        complete_by_insertion(instance_, best_order, static_cast<int>(prefix.size()), missing);
    if (!solved_.count(completion) && !pending_orders_.count(completion))
      submit_order(completion, "completion", std::nullopt);
    std::vector<double> preference(n_, -kInf), child_bound(n_, -kInf);
    for (std::size_t i = 0; i < completion.size(); ++i)
      preference[relax_.waypoint_index(completion[i])] = -static_cast<double>(i);
    if (reply.contains("least_by_first"))
      for (const auto& [id, least] : reply["least_by_first"].items())
        child_bound[relax_.waypoint_index(std::stoi(id))] = least.is_null() ? kInf : least.get<double>();
    branch(node, value, nullptr, &preference, std::make_shared<const std::vector<int>>(completion), &child_bound,
           source, enumeration);
  }

  void handle(WorkerPool::Outcome&& o) {
    auto it = flight_.find(o.ticket);
    if (it == flight_.end()) return;
    InFlight f = std::move(it->second);
    flight_.erase(it);
    if (!f.is_relaxation) pending_orders_.erase(f.ids);
    const bool skipped = o.ok && o.reply.contains("skipped");
    if (skipped || (!o.ok && stop_.has_value())) {  // not run: the deadline had passed, or killed on stopping
      if (f.node) open_.push_back(std::move(*f.node));
      if (skipped) stop_as(SearchOutcome::TimeLimit);
      return;
    }
    if (!f.is_relaxation) {
      Result r;
      std::vector<double> final_x;
      if (o.ok) {
        SolveReply reply = solve_reply_from_json(o.reply, instance_);
        r = std::move(reply.result);
        final_x = std::move(reply.final_x);
        ++nlp_solves_;
        if (r.status == Status::Interrupted || (r.status == Status::TimeLimit && out_of_time())) {
          if (f.node) open_.push_back(std::move(*f.node));  // cut short: not an answer for this order
          stop_as(r.status == Status::Interrupted ? SearchOutcome::Interrupted : SearchOutcome::TimeLimit);
          return;
        }
      } else {
        r.status = Status::NumericalFailure;  // the worker died or overran: a failed order
      }
      solved_[f.ids] = has_solution(r.status) ? r.energy : kInf;
      if (f.node) ++nodes_, close(*f.node, kInf, {kOwnOrder, -1});
      offer(std::move(r), f.ids, f.source, std::move(final_x));
      return;
    }

    Node node = std::move(*f.node);
    if (options_.bound == Options::Bound::Subset) {
      handle_subset(std::move(node), o);
      return;
    }
    NlpSummary s;
    if (o.ok) {
      s.status = status_from_string(o.reply.at("status").get<std::string>());
      s.objective = o.reply.value("objective", 0.0);
      ++nlp_solves_;
      if (s.status == Status::Interrupted || (s.status == Status::TimeLimit && out_of_time())) {
        open_.push_back(std::move(node));  // not processed: stays open with its bound
        stop_as(s.status == Status::Interrupted ? SearchOutcome::Interrupted : SearchOutcome::TimeLimit);
        return;
      }
    } else {
      s.status = Status::NumericalFailure;
    }
    ++nodes_;
    double value = node.bound;
    std::shared_ptr<const std::vector<double>> child_start = node.start;
    if (has_solution(s.status) && o.reply.contains("x")) {
      value = std::max(s.objective, node.bound);
      auto x = std::make_shared<const std::vector<double>>(o.reply["x"].get<std::vector<double>>());
      if (relax_.is_integral(x->data())) {
        // The relaxation's solution is an order: solve it as such and fathom the node
        // (a local solve: "pseudo-optimal", not a proof that the subtree holds nothing better).
        if (const auto order = relax_.order(x->data())) {
          if (!solved_.count(*order) && !pending_orders_.count(*order))
            submit_order(*order, "integral relaxation", std::nullopt);
          close(node, value, {});
          return;
        }
      }
      for (const std::vector<int>& order :
           {greedy_rounding(relax_, node.state, *x), proximity_rounding(relax_, node.state, *x)}) {
        const std::vector<int> ids = ids_of(order);
        if (!solved_.count(ids) && !pending_orders_.count(ids)) submit_order(ids, "rounding", std::nullopt);
      }
      child_start = std::move(x);
    } else {
      // A failed local solve bounds nothing: branch with the parent's bound (a subtree is
      // never discarded on a failure).
      ++relaxation_failures_;
    }
    // Non-convex relaxation: a local optimum of it is not a lower bound of the subtree,
    // so this pruning is a heuristic ("pseudo-optimal" answers, docs/formulation.md, section 4).
    if (prunes(value)) {
      ++pruned_;
      close(node, value, {});
      return;
    }
    branch(node, value, child_start);
  }

  void search() {
    workers_ = resolve_jobs(options_.jobs);
    pool_.emplace(workers_, [this](const nlohmann::json& task) {
      return run_branch_and_bound_task(instance_, relax_, fixed_options_, task, stop_token_);
    });
    runner_.emplace(*pool_);
    budget_ = deadline_ > 0 ? options_.time_limit_s + kDrainAfterTimeLimit_s + 1.0 : 0.0;

    double next_log = elapsed() + options_.log_interval_s;
    if (!stop_) {
      progress_line("start: ");
      // On a stop the running solves may end (they have the deadline themselves) and what
      // they found is kept; unfinished nodes go back among the open ones for the bound.
      RunLimits limits;
      limits.stop = &stop_token_;
      limits.deadline = deadline_;
      limits.grace_s = kDrainAfterTimeLimit_s;
      limits.interrupt_grace_s = kDrainAfterInterrupt_s;
      limits.max_in_flight = workers_;
      RunHooks hooks;
      hooks.refill = [this] { return dispatch_one(); };
      hooks.on_outcome = [&](WorkerPool::Outcome& o) { handle(std::move(o)); };
      hooks.on_stop = [&](SearchOutcome why) {
        if (!stop_) stop_ = why == SearchOutcome::Interrupted ? SearchOutcome::Interrupted : SearchOutcome::TimeLimit;
      };
      hooks.tick = [&] {
        look_at_shared();
        if (!stop_ && elapsed() >= next_log) {
          progress_line("");
          next_log = elapsed() + options_.log_interval_s;
        }
      };
      runner_->run(limits, hooks);
      // Nothing in flight and nodes still open: the node limit held them back.
      if (!stop_ && !open_.empty() && options_.node_limit > 0 && nodes_ >= options_.node_limit)
        stop_ = SearchOutcome::NodeLimit;
      if (!stop_ && options_.open_limit > 0 && static_cast<long>(open_.size()) >= options_.open_limit)
        stop_ = SearchOutcome::NodeLimit;
    }
  }

  // What the proof rests on (subset bound): every leaf, closed or open, its bound and the
  // enumeration behind it, and the incumbent.
  void write_certificate(double best_bound) {
    TreeCertificate& c = *certificate_;
    c = TreeCertificate{};
    c.instance = instance_;
    c.segments = options_.setup.segments;
    c.min_phase_duration = options_.setup.min_phase_duration;
    c.mesh_tolerance = options_.mesh.tolerance;
    c.prune_tolerance = options_.prune_tolerance;
    c.energy_tolerance = kCertificateEnergyTolerancePerMesh * options_.mesh.tolerance;
    c.subtrees = options_.subtrees;
    if (have_incumbent_) c.incumbent_order = incumbent_.order, c.incumbent_energy = incumbent_energy_;
    if (shared_ && shared_->energy < c.incumbent_energy)
      c.incumbent_order = shared_->order, c.incumbent_energy = shared_->energy;
    c.lower_bound = best_bound;
    c.enumerations = std::move(enumerations_);
    c.nodes = std::move(leaves_);
    for (CertificateNode& leaf : c.nodes) {
      if (leaf.enumeration != kOwnOrder) continue;
      // A complete order: its bound is its energy, an enumeration of its last visit.
      const auto it = solved_.find(leaf.prefix);
      leaf.enumeration = -1;
      if (it == solved_.end()) {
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
    for (const Node& node : open_)
      c.nodes.push_back(
          CertificateNode{prefix_ids(node.state), false, node.bound, node.source.enumeration, node.source.first});
    for (CertificateNode& leaf : c.nodes)
      if (leaf.enumeration == kRestriction) leaf.enumeration = -1, leaf.first = -1, leaf.restricted = true;
    c.restriction = restricted_certificate_;
  }

  // After the search: the bound, the gap, the projection, the certificate and the result.
  Result finish() {
    for (auto& [ticket, f] : flight_)
      if (f.node) open_.push_back(std::move(*f.node));
    flight_.clear();

    next_shared_look_ = 0.0;  // one last look, whatever the interval
    look_at_shared();
    const bool exhausted = open_.empty() && !stop_;
    const double best = best_known();
    const double best_bound = exhausted ? best : std::min(lowest_open_bound(), best);
    const double gap = relative_gap(best, best_bound);
    const SearchOutcome outcome = exhausted || !stop_ ? SearchOutcome::Complete : *stop_;
    progress_line((std::string("done (") + (exhausted ? "tree exhausted" : to_string(outcome)) + "): ").c_str());
    // On an exhausted tree the estimate is its count (the leaves' weights sum to 1).
    const std::optional<double> estimated_nodes = tree_size_.nodes(created_);
    if (!exhausted) {
      char buf[240];
      if (estimated_nodes)
        std::snprintf(buf, sizeof buf,
                      "tree: %s of it closed (tree weight of %ld leaves); %ld nodes so far of about %.3g, "
                      "about %s at this rate (a low estimate while the open part is the deep one)",
                      format_percent(tree_size_.covered()).c_str(), tree_size_.leaves(), created_, *estimated_nodes,
                      format_duration(*estimated_nodes / created_ * elapsed()).c_str());
      else
        std::snprintf(buf, sizeof buf, "tree: %ld nodes so far; no leaf closed yet, no estimate of its size", created_);
      say(buf);
    }

    if (certificate_ && options_.bound == Options::Bound::Subset) write_certificate(best_bound);

    Result result;
    if (have_incumbent_) {
      result = std::move(incumbent_);
      if (!incumbent_final_x_.empty()) sample_solution(instance_, fixed_options_, incumbent_final_x_, result);
    } else {
      // A tree exhausted without an incumbent closed every node as infeasible (joint limits).
      result = unsolved_result(instance_, {},
                               exhausted                             ? Status::Infeasible
                               : stop_ == SearchOutcome::TimeLimit   ? Status::TimeLimit
                               : stop_ == SearchOutcome::Interrupted ? Status::Interrupted
                               : stop_ == SearchOutcome::NodeLimit   ? Status::NotRun
                                                                     : Status::NumericalFailure);
    }
    result.instance = instance_;
    // An outside incumbent makes it another method in every table (as multistart+ls is).
    result.method = options_.incumbent == Options::IncumbentSource::Multistart ? "bnb+multistart" : "bnb";
    result.search = outcome;
    result.wall_time_s = elapsed();
    result.nlp_solves = static_cast<int>(nlp_solves_);
    auto report = std::make_shared<TreeSearchReport>();  // a multistart incumbent's own report goes
    report->nodes = nodes_;
    report->best_bound = best_bound;
    report->gap = gap;
    report->time_to_incumbent_s = history_.empty() ? std::nan("") : history_.back().time_s;
    report->incumbent_history = history_;
    report->subset_bound = options_.bound == Options::Bound::Subset;
    BnbTreeRecord& tree = report->bnb.emplace();
    tree.task_failures = runner_->failures();
    tree.open_nodes = static_cast<long>(open_.size());
    tree.pruned_nodes = pruned_;
    tree.infeasible_nodes = infeasible_;
    tree.relaxation_failures = relaxation_failures_;
    tree.exact_nodes = exact_nodes_;
    tree.nodes_below_cutoff = below_cutoff_;
    tree.orders_solved = static_cast<long>(solved_.size());
    tree.root_bound = root_bound_;
    tree.tree_nodes = created_;
    if (shared_ && shared_->energy < incumbent_energy_)
      tree.shared_incumbent = IncumbentRecord{0.0, shared_->energy, shared_->order, "", -1};
    tree.restriction = restriction_record_;
    tree.estimate = {estimated_nodes ? *estimated_nodes : std::nan(""), tree_size_.leaves(), tree_size_.covered(),
                     estimated_nodes && created_ > 0 ? *estimated_nodes / created_ * elapsed() : std::nan("")};
    tree.bound_note =
        options_.bound == Options::Bound::Subset
            ? "best_bound: the least subset bound of the open nodes (every order of a few remaining waypoints after "
              "the node's prefix, each a fixed-order NLP solved locally on a refined mesh): a bound as far as those "
              "NLPs reach their global optima; a complete search is optimal in that sense"
            : "best_bound and gap are values of a non-convex relaxation solved locally, not certificates: a complete "
              "search is pseudo-optimal";
    tree.options = options_.to_json();
    result.report = std::move(report);
    return result;
  }

  const Instance& instance_;
  const BranchAndBoundOptions& options_;
  const std::function<void(const std::string&)>& log_;
  const StopToken& stop_token_;
  TreeCertificate* certificate_;
  FixedOrderOptions fixed_options_;
  double t0_ = 0.0;
  double deadline_ = 0.0;  // monotonic_seconds; 0 = none
  AssignmentRelaxation relax_;
  int n_ = 0;
  // --- incumbent, and every order solved so far (waypoint ids -> energy, inf on failure)
  std::map<std::vector<int>, double> solved_;
  Result incumbent_;
  std::vector<double> incumbent_final_x_;  // offer's final_x of the incumbent
  bool have_incumbent_ = false;
  double incumbent_energy_ = kInf;
  std::vector<IncumbentRecord> history_;
  long nlp_solves_ = 0, nodes_ = 0, pruned_ = 0, infeasible_ = 0, relaxation_failures_ = 0, exact_nodes_ = 0,
       below_cutoff_ = 0;
  double root_bound_ = -kInf;  // subset bound: the root's, when it was solved whole
  std::optional<SearchOutcome> stop_;  // why the search ended before the tree did, once it has
  // The proof as it grows (subset bound): every valid enumeration, and the tree's leaves.
  std::vector<CertificateEnumeration> enumerations_;
  std::vector<CertificateNode> leaves_;
  TreeSizeEstimate tree_size_;
  long created_ = 1;  // nodes of the tree so far, the root and every child (pruned or not)
  // A lower energy than the own incumbent that another search wrote to the shared file:
  // it prunes as the incumbent does.
  std::optional<SharedIncumbent> shared_;
  double next_shared_look_ = 0.0;
  std::optional<RestrictionBound> restriction_;
  std::shared_ptr<const TreeCertificate> restricted_certificate_;  // what restriction_ rests on
  nlohmann::json restriction_record_;
  std::vector<Node> open_;
  long seq_ = 0;
  long prefer_seq_ = -1;  // dive: the favourite child of the node expanded last
  std::map<int, InFlight> flight_;
  std::set<std::vector<int>> pending_orders_;
  int workers_ = 0;
  std::optional<WorkerPool> pool_;
  std::optional<TaskRunner> runner_;
  // A worker overrunning the deadline by this much is killed (Ipopt checks its limit
  // once per iteration; a hung solve must not hold the run).
  double budget_ = 0.0;
};

}  // namespace

Result run_branch_and_bound(const Instance& instance, const BranchAndBoundOptions& options,
                            const std::function<void(const std::string&)>& log, const StopToken& stop_token,
                            TreeCertificate* certificate) {
  options.validate(instance);
  return BranchAndBoundSearch(instance, options, log, stop_token, certificate).run();
}

}  // namespace multigoal
