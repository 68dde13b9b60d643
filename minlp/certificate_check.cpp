#include "minlp/certificate_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "base/infinity.hpp"
#include "base/number_format.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {

namespace {

// Bounds and energies copied from the same double must agree to rounding.
constexpr double kSameValue = 1e-12;

using Ids = std::vector<int>;

std::string ids_text(const Ids& ids) { return ids.empty() ? "(root)" : "[" + format_order(ids) + "]"; }

bool has_prefix(const Ids& longer, const Ids& prefix) {
  return prefix.size() <= longer.size() && std::equal(prefix.begin(), prefix.end(), longer.begin());
}

// An order of the instance restricted to its own waypoints, solved on the finer mesh from
// the other initial guess than the search's; from the search's guess when that one fails.
nlohmann::json resolve(const TreeCertificate& c, const CertificateCheckOptions& o, const Ids& order) {
  const Instance restricted = instance_restricted_to(c.instance, order);
  FixedOrderOptions f;
  f.segments = o.segments;
  f.min_phase_duration = c.min_phase_duration;
  f.mesh.tolerance = o.mesh_tolerance;
  f.mesh.max_segments = std::max(f.mesh.max_segments, 4 * o.segments);
  f.samples = 2;
  Result r;
  for (DurationGuess guess : {DurationGuess::Spline, DurationGuess::Surrogate}) {
    f.guess = guess;
    r = solve_fixed_order(restricted, order, f);
    if (is_accurate(r.status) || r.status == Status::Infeasible) break;
  }
  nlohmann::json reply = {{"status", to_string(r.status)}};
  if (is_accurate(r.status)) reply["energy"] = r.energy;
  return reply;
}

struct Resolved {
  double energy = kInf;  // +inf: infeasible
  bool known = false;    // false: no accurate solve and no proof of infeasibility
};

// The checks of one certificate, and of the restricted tree's it nests (its bounds read
// by the restricted nodes) by a Checker of its own that shares the re-solves.
class Checker {
 public:
  Checker(const TreeCertificate& c, const CertificateCheckOptions& o, CertificateCheck& out,
          std::map<Ids, Resolved>& resolved, std::string where = "")
      : c_(c), o_(o), out_(out), n_(static_cast<int>(c.instance.waypoints.size())), resolved_(resolved),
        where_(std::move(where)) {
    if (c.restriction)
      restricted_ = std::make_unique<Checker>(*c.restriction, o, restricted_out_, resolved, where_ + "restriction: ");
  }

  bool structure();
  bool evidence();
  bool resolve_all(const std::function<void(const std::string&)>& log);
  bool bounds();

 private:
  bool fail(int node, const std::string& why) {
    out_.failing_node = node;
    out_.failure = where_ + (node >= 0 ? "node " + std::to_string(node) + " " + ids_text(c_.nodes[node].prefix) + ": " + why : why);
    return false;
  }
  // A failure of the restricted tree's own checks, as this certificate's.
  bool fail_restricted() {
    out_.failing_node = -1;
    out_.failure = restricted_out_.failure;
    return false;
  }
  bool restricted_structure();
  // The orders of a node's enumeration its bound is the least of (the full orders, prefix included).
  std::vector<Ids> relevant_orders(const CertificateNode& node) const {
    std::vector<Ids> orders;
    const CertificateEnumeration& e = c_.enumerations[node.enumeration];
    for (const auto& [perm, energy] : e.orders) {
      if (node.first >= 0 && perm.front() != node.first) continue;
      Ids order = e.prefix;
      order.insert(order.end(), perm.begin(), perm.end());
      orders.push_back(std::move(order));
    }
    return orders;
  }

  bool in_part(int node) const { return node % o_.parts == o_.part; }

  // The leaves compatible with `prefix` (ids, some of this certificate's waypoints): the
  // one it extends, or every one extending it. Their prefixes partition the orders
  // (structure), so every order beginning with `prefix` lies below one of them.
  std::vector<int> compatible_leaves(const Ids& prefix) const {
    std::vector<int> leaves;
    for (int i = 0; i < out_.nodes; ++i) {
      const Ids& p = c_.nodes[i].prefix;
      if (has_prefix(prefix, p)) return {i};
      if (has_prefix(p, prefix)) leaves.push_back(i);
    }
    return leaves;
  }
  // `prefix` (ids of the instance that nests this certificate) restricted to this
  // certificate's waypoints.
  Ids restricted_prefix(const Ids& prefix) const {
    Ids q;
    for (int id : prefix)
      if (c_.instance.index_of(id) >= 0) q.push_back(id);
    return q;
  }
  // The least stated bound of the leaves compatible with `prefix` (the floor the search
  // gave a node of that prefix), and the same re-derived from their re-solved orders
  // (nullopt naming an order not solved again).
  double stated_floor(const Ids& prefix) const {
    double least = kInf;
    for (int i : compatible_leaves(restricted_prefix(prefix))) least = std::min(least, c_.nodes[i].bound);
    return least;
  }
  std::optional<double> resolved_floor(const Ids& prefix, Ids& unsolved) const;
  // The least re-solved energy a leaf's bound rests on (for a restricted leaf, its floor
  // in the certificate this one nests); nullopt naming an order not solved again.
  std::optional<double> resolved_bound(int leaf, Ids& unsolved) const;
  // The orders a leaf's bound rests on, and those the floor of `prefix` does.
  void leaf_orders(int leaf, std::set<Ids>& wanted) const {
    if (c_.nodes[leaf].restricted) restricted_->floor_orders(c_.nodes[leaf].prefix, wanted);
    else if (c_.nodes[leaf].enumeration >= 0)
      for (Ids& order : relevant_orders(c_.nodes[leaf])) wanted.insert(std::move(order));
  }
  void floor_orders(const Ids& prefix, std::set<Ids>& wanted) const {
    for (int i : compatible_leaves(restricted_prefix(prefix))) leaf_orders(i, wanted);
  }
  // The largest relative change of a stated energy in its re-solve, over this certificate
  // and the one it nests.
  double largest_energy_difference() const;

  const TreeCertificate& c_;
  const CertificateCheckOptions& o_;
  CertificateCheck& out_;
  const int n_;
  std::map<Ids, Resolved>& resolved_;
  const std::string where_;  // "" or "restriction: ", before every failure
  CertificateCheck restricted_out_;
  std::unique_ptr<Checker> restricted_;
};

std::optional<double> Checker::resolved_bound(int leaf, Ids& unsolved) const {
  const CertificateNode& node = c_.nodes[leaf];
  if (node.restricted) return restricted_->resolved_floor(node.prefix, unsolved);
  if (node.enumeration < 0) return -kInf;  // an open leaf without a bound
  double least = kInf;
  for (const Ids& order : relevant_orders(node)) {
    const auto it = resolved_.find(order);
    if (it == resolved_.end() || !it->second.known) {
      unsolved = order;
      return std::nullopt;
    }
    least = std::min(least, it->second.energy);
  }
  return least;
}

std::optional<double> Checker::resolved_floor(const Ids& prefix, Ids& unsolved) const {
  double least = kInf;
  for (int i : compatible_leaves(restricted_prefix(prefix))) {
    const std::optional<double> bound = resolved_bound(i, unsolved);
    if (!bound) return std::nullopt;
    least = std::min(least, *bound);
  }
  return least;
}

double Checker::largest_energy_difference() const {
  double largest = restricted_ ? restricted_->largest_energy_difference() : 0.0;
  for (const CertificateEnumeration& e : c_.enumerations)
    for (const auto& [perm, energy] : e.orders) {
      Ids order = e.prefix;
      order.insert(order.end(), perm.begin(), perm.end());
      const auto it = resolved_.find(order);
      if (it != resolved_.end() && it->second.known && std::isfinite(energy) && std::isfinite(it->second.energy))
        largest = std::max(largest, std::abs(it->second.energy - energy) / std::abs(energy));
    }
  return largest;
}

// The nested certificate is of this instance restricted to fewer of its waypoints, solved
// as this one was (its orders are re-solved as this certificate's are), and of its whole tree.
bool Checker::restricted_structure() {
  for (int i = 0; i < out_.nodes; ++i)
    if (c_.nodes[i].restricted && !restricted_) return fail(i, "rests on a restricted tree, but the certificate nests none");
  if (!restricted_) return true;
  const TreeCertificate& r = *c_.restriction;
  Ids kept;  // a waypoint the instance has not fails the fingerprint below
  for (const Waypoint& w : r.instance.waypoints) kept.push_back(w.id);
  if (kept.size() >= c_.instance.waypoints.size()) return fail(-1, "restriction: it keeps every waypoint");
  if (instance_fingerprint(r.instance) != instance_fingerprint(instance_restricted_to(c_.instance, kept)))
    return fail(-1, "restriction: its instance is not this one restricted to its waypoints");
  if (r.segments != c_.segments || r.min_phase_duration != c_.min_phase_duration ||
      r.mesh_tolerance != c_.mesh_tolerance || r.energy_tolerance != c_.energy_tolerance)
    return fail(-1, "restriction: solved with other settings (segments, minimum phase duration, mesh or energy "
                    "tolerance) than the tree it bounds");
  if (!restricted_->structure()) return fail_restricted();
  out_.restriction_waypoints = static_cast<int>(kept.size());
  out_.restriction_nodes = restricted_out_.nodes;
  return true;
}

bool Checker::structure() {
  std::set<int> ids;
  for (const Waypoint& w : c_.instance.waypoints) ids.insert(w.id);
  out_.waypoints = n_;
  out_.nodes = static_cast<int>(c_.nodes.size());
  if (!c_.subtrees.empty())
    return fail(-1, "the certificate covers " + std::to_string(c_.subtrees.size()) +
                        " parts of the tree only: merge it with the others first (bnb merge)");
  if (c_.nodes.empty()) return fail(-1, "no nodes: the certificate covers no order");
  std::map<Ids, int> leaf_of;
  for (int i = 0; i < out_.nodes; ++i) {
    const Ids& p = c_.nodes[i].prefix;
    std::set<int> seen;
    for (int id : p) {
      if (!ids.count(id)) return fail(i, "waypoint " + std::to_string(id) + " is not one of the instance's");
      if (!seen.insert(id).second) return fail(i, "waypoint " + std::to_string(id) + " appears twice");
    }
    if (!leaf_of.emplace(p, i).second) return fail(i, "the same prefix as node " + std::to_string(leaf_of[p]));
    (c_.nodes[i].closed ? out_.closed_nodes : out_.open_nodes)++;
  }
  // Sorted, every prefix extending a leaf follows it at once.
  for (auto it = leaf_of.begin(); std::next(it) != leaf_of.end(); ++it)
    if (has_prefix(std::next(it)->first, it->first))
      return fail(std::next(it)->second, "extends node " + std::to_string(it->second) + " " + ids_text(it->first) +
                                              ": the two cover the same orders");
  // Below every inner prefix (a proper prefix of a leaf), each waypoint not in it must
  // lead on to a leaf or another inner prefix: then the leaves cover every order.
  std::set<Ids> inner;
  for (const auto& [p, i] : leaf_of)
    for (std::size_t k = 0; k < p.size(); ++k) inner.insert(Ids(p.begin(), p.begin() + k));
  for (const Ids& t : inner)
    for (int id : ids) {
      if (std::find(t.begin(), t.end(), id) != t.end()) continue;
      Ids child = t;
      child.push_back(id);
      if (!leaf_of.count(child) && !inner.count(child))
        return fail(-1, "the orders beginning " + ids_text(child) + " are covered by no node");
    }
  auto factorial = [](int k) {
    long double f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  for (const CertificateNode& node : c_.nodes) out_.completions += factorial(n_ - static_cast<int>(node.prefix.size()));
  out_.orders = factorial(n_);
  if (!c_.incumbent_order.empty()) {
    Ids sorted = c_.incumbent_order;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != Ids(ids.begin(), ids.end())) return fail(-1, "the incumbent order is not an order of the instance");
  } else if (std::isfinite(c_.incumbent_energy)) {
    return fail(-1, "an incumbent energy without an order");
  }
  return restricted_structure();
}

bool Checker::evidence() {
  if (restricted_ && !restricted_->evidence()) return fail_restricted();
  const double level = c_.incumbent_energy * (1.0 - c_.prune_tolerance);
  double least_open = kInf;
  std::set<int> used;
  for (int i = 0; i < out_.nodes; ++i) {
    const CertificateNode& node = c_.nodes[i];
    if (node.restricted) {
      ++out_.restricted_nodes;
      const double floor = restricted_->stated_floor(node.prefix);
      if (node.bound > -kInf && !(node.bound <= floor + kSameValue * std::abs(floor)))
        return fail(i, "bound " + format_number(node.bound, 10) + " is above the least bound of the restricted tree's "
                       "leaves compatible with it, " + format_number(floor, 10));
      if (node.closed && !(node.bound >= level))
        return fail(i, "closed, but its bound " + format_number(node.bound, 10) + " is below the incumbent's pruning level " +
                           format_number(level, 10));
      if (!node.closed) least_open = std::min(least_open, node.bound);
      continue;
    }
    if (node.enumeration < 0) {
      if (node.closed) return fail(i, "closed without an enumeration to bound it");
      if (node.bound > -kInf) return fail(i, "a bound without an enumeration");
      least_open = -kInf;
      continue;
    }
    if (node.enumeration >= static_cast<int>(c_.enumerations.size()))
      return fail(i, "enumeration " + std::to_string(node.enumeration) + " does not exist");
    used.insert(node.enumeration);
    const CertificateEnumeration& e = c_.enumerations[node.enumeration];
    const std::string which = "enumeration " + std::to_string(node.enumeration);
    if (!has_prefix(node.prefix, e.prefix))
      return fail(i, which + " is of prefix " + ids_text(e.prefix) + ", not a prefix of this node's");
    if (e.subset.empty()) return fail(i, which + " has no subset");
    for (int id : e.subset) {
      if (c_.instance.index_of(id) < 0) return fail(i, which + ": waypoint " + std::to_string(id) + " is not the instance's");
      if (std::find(e.prefix.begin(), e.prefix.end(), id) != e.prefix.end())
        return fail(i, which + ": waypoint " + std::to_string(id) + " is in its prefix and its subset");
    }
    Ids subset = e.subset;
    std::sort(subset.begin(), subset.end());
    if (std::adjacent_find(subset.begin(), subset.end()) != subset.end()) return fail(i, which + ": a waypoint twice in its subset");
    // Every order of the subset, once each: the bound is the least of all of them.
    std::set<Ids> perms;
    for (const auto& [perm, energy] : e.orders) {
      Ids sorted = perm;
      std::sort(sorted.begin(), sorted.end());
      if (sorted != subset) return fail(i, which + ": " + ids_text(perm) + " is not an order of its subset");
      if (!perms.insert(perm).second) return fail(i, which + ": order " + ids_text(perm) + " listed twice");
    }
    long double all = 1;
    for (std::size_t k = 2; k <= subset.size(); ++k) all *= k;
    if (static_cast<long double>(perms.size()) != all)
      return fail(i, which + " lists " + std::to_string(perms.size()) + " of the " + format_number(static_cast<double>(all)) +
                         " orders of its subset");
    if (node.first >= 0) {
      if (!std::binary_search(subset.begin(), subset.end(), node.first))
        return fail(i, "first waypoint " + std::to_string(node.first) + " is not in the subset of " + which);
      if (node.prefix.size() <= e.prefix.size() || node.prefix[e.prefix.size()] != node.first)
        return fail(i, "bounded by the orders of " + which + " beginning with " + std::to_string(node.first) +
                           ", but its prefix does not visit " + std::to_string(node.first) + " there");
    }
    double least = kInf;
    for (const auto& [perm, energy] : e.orders)
      if (node.first < 0 || perm.front() == node.first) least = std::min(least, energy);
    if (node.bound > least * (1 + kSameValue))
      return fail(i, "bound " + format_number(node.bound, 10) + " is above the least energy of its orders, " +
                         format_number(least, 10));
    if (node.closed && !(node.bound >= level))
      return fail(i, "closed, but its bound " + format_number(node.bound, 10) + " is below the incumbent's pruning level " +
                         format_number(level, 10));
    if (!node.closed) least_open = std::min(least_open, node.bound);
  }
  out_.enumerations_used = static_cast<int>(used.size()) + (restricted_ ? restricted_out_.enumerations_used : 0);
  const double stated = std::min(least_open, c_.incumbent_energy);
  if (std::isfinite(c_.lower_bound) && c_.lower_bound > stated * (1 + kSameValue))
    return fail(-1, "its lower bound " + format_number(c_.lower_bound, 10) + " is above the least of its open nodes and "
                    "incumbent, " + format_number(stated, 10));
  return true;
}

bool Checker::resolve_all(const std::function<void(const std::string&)>& log) {
  std::set<Ids> wanted;
  if (!c_.incumbent_order.empty()) wanted.insert(c_.incumbent_order);
  for (int i = 0; i < out_.nodes; ++i)
    if (in_part(i)) leaf_orders(i, wanted);
  std::vector<nlohmann::json> tasks;
  std::vector<Ids> orders(wanted.begin(), wanted.end());
  for (const Ids& order : orders) tasks.push_back({{"order", order}});
  if (log) log("re-solving " + std::to_string(tasks.size()) + " orders on a finer mesh (" + std::to_string(o_.segments) +
               " segments per phase first, tolerance " + format_number(o_.mesh_tolerance) + ") from the spline guess");
  WorkerPool pool(resolve_jobs(o_.jobs),
                  [&](const nlohmann::json& task) { return resolve(c_, o_, task.at("order").get<Ids>()); });
  const double started = monotonic_seconds();
  double next_log = started + 10;
  int done = 0;
  bool out_of_time = false;
  std::map<int, std::size_t> order_of_ticket;
  for (std::size_t i = 0; i < tasks.size(); ++i) order_of_ticket[pool.submit(tasks[i], 0.0)] = i;
  while (done < static_cast<int>(tasks.size())) {
    if (o_.time_limit_s > 0 && monotonic_seconds() - started > o_.time_limit_s) {
      out_of_time = true;
      break;
    }
    std::optional<WorkerPool::Outcome> o = pool.wait_any(1.0);
    if (!o) continue;
    ++done;
    Resolved r;
    if (o->ok) {
      const std::string status = o->reply.at("status").get<std::string>();
      if (o->reply.contains("energy")) r.energy = o->reply["energy"].get<double>(), r.known = true;
      else if (status == to_string(Status::Infeasible)) r.known = true, ++out_.infeasible_orders;
    }
    resolved_[orders[order_of_ticket.at(o->ticket)]] = r;
    if (log && monotonic_seconds() >= next_log) {
      log("re-solved " + std::to_string(done) + " of " + std::to_string(tasks.size()) + " orders");
      next_log = monotonic_seconds() + 10;
    }
  }
  out_.orders_resolved = done;
  if (out_of_time) {
    pool.kill_running("check time limit");
    return fail(-1, "time limit: " + std::to_string(done) + " of " + std::to_string(tasks.size()) +
                    " orders re-solved, the rest not checked");
  }
  out_.largest_energy_difference = largest_energy_difference();
  return true;
}

bool Checker::bounds() {
  out_.tolerance = c_.prune_tolerance + c_.energy_tolerance;
  double incumbent = kInf;
  if (!c_.incumbent_order.empty()) {
    const Resolved& r = resolved_.at(c_.incumbent_order);
    if (!r.known || !std::isfinite(r.energy)) return fail(-1, "the incumbent order could not be solved again");
    incumbent = r.energy;
    const double difference = std::abs(incumbent - c_.incumbent_energy) / std::abs(c_.incumbent_energy);
    if (difference > c_.energy_tolerance)
      return fail(-1, "the incumbent's energy " + format_number(c_.incumbent_energy, 10) + " is " +
                      format_number(difference, 3) + " from its re-solve " + format_number(incumbent, 10) +
                      " (tolerance " + format_number(c_.energy_tolerance, 3) + ")");
  }
  out_.incumbent_energy = incumbent;
  double lower = incumbent;
  for (int i = 0; i < out_.nodes; ++i) {
    const CertificateNode& node = c_.nodes[i];
    if (!in_part(i)) continue;
    if (!node.restricted && node.enumeration < 0) {
      lower = -kInf;
      continue;
    }
    Ids unsolved;
    const std::optional<double> bound = resolved_bound(i, unsolved);
    if (!bound) return fail(i, "order " + ids_text(unsolved) + " of its bound could not be solved again");
    const double least = *bound;
    if (node.closed) {
      const double level = incumbent * (1.0 - out_.tolerance);
      if (!(least >= level))
        return fail(i, "re-solved, its bound is " + format_number(least, 10) + ", below the incumbent's " +
                           format_number(incumbent, 10) + " less the tolerance (" + format_number(level, 10) + ")");
    } else {
      if (std::isfinite(node.bound) && !(least >= node.bound * (1.0 - c_.energy_tolerance)))
        return fail(i, "re-solved, its bound is " + format_number(least, 10) + ", below the stated " +
                           format_number(node.bound, 10));
      lower = std::min(lower, least);
    }
  }
  out_.lower_bound = lower;
  out_.complete = out_.open_nodes == 0;
  return true;
}

}  // namespace

const OptionTable<CertificateCheckOptions>& certificate_check_option_table() {
  using namespace option_range;
  using O = CertificateCheckOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("segments", "--segments", &O::segments, closed(1, 64),
                  "Collocation segments per phase of the re-solves' first pass")
          .number("mesh_tolerance", "--mesh-tol", &O::mesh_tolerance, closed(1e-10, 1e-2),
                  "Mesh refinement tolerance of the re-solves")
          .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Worker processes re-solving orders", "number of cores")
          .number("time_limit_s", "--time-limit", &O::time_limit_s, at_least(0),
                  "Wall-clock limit [s]; a check cut short does not hold", "none")
          .number("part", "--part", &O::part, at_least(0),
                  "Re-solve only the leaves i with i % --parts == this (the rest of the check is whole)")
          .number("parts", "--parts", &O::parts, closed(1, 1e6), "Parts the leaves are split into (see --part)");
  return table;
}

void CertificateCheckOptions::validate() const {
  certificate_check_option_table().validate(*this);
  if (part >= parts)
    throw InputError("part (--part) " + std::to_string(part) + ": must be below --parts " + std::to_string(parts));
}

CertificateCheck check_certificate(const TreeCertificate& certificate, const CertificateCheckOptions& options,
                                   const std::function<void(const std::string&)>& log) {
  options.validate();
  CertificateCheck out;
  out.part = options.part;
  out.parts = options.parts;
  const double started = monotonic_seconds();
  std::map<Ids, Resolved> resolved;
  Checker checker(certificate, options, out, resolved);
  out.holds = checker.structure() && checker.evidence() && checker.resolve_all(log) && checker.bounds();
  out.wall_time_s = monotonic_seconds() - started;
  return out;
}

}  // namespace multigoal
