#include "minlp/branch_and_bound_options.hpp"

#include <set>
#include <string>
#include <vector>

#include "base/number_format.hpp"
#include "base/option_table.hpp"
#include "run/worker_pool.hpp"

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
          .number("restriction_levels", "--restriction-levels", &Options::restriction_levels, closed(1, 8),
                  "Restricted trees nested in all: each floored by a restriction of its own, R * R / N waypoints of "
                  "its N (1: the restricted tree has none)")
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
  } else if (restriction_levels > 1) {
    throw InputError("--restriction-levels needs --restriction-size");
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
  if (restriction_size == 0) j.erase("restriction_share"), j.erase("restriction_levels");
  if (!subtrees.empty()) j["subtrees"] = subtrees;
  return j;
}

}  // namespace multigoal
