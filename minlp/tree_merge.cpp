#include "minlp/tree_merge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "base/infinity.hpp"
#include "base/relative_gap.hpp"
#include "model/instance.hpp"

namespace multigoal {

namespace {

using Ids = std::vector<int>;

bool starts_with(const Ids& longer, const Ids& prefix) {
  return prefix.size() <= longer.size() && std::equal(prefix.begin(), prefix.end(), longer.begin());
}

std::string prefix_text(const Ids& ids) { return "[" + format_order(ids) + "]"; }

void check_same_settings(const TreeCertificate& ramp_up, const TreeCertificate& part, const std::string& name) {
  if (instance_fingerprint(part.instance) != instance_fingerprint(ramp_up.instance))
    throw InputError(name + ": a certificate of another instance ('" + part.instance.name + "')");
  if (part.restriction || ramp_up.restriction)
    throw InputError(name + ": its bounds rest on a restricted tree, which a merge of parts does not nest");
  if (part.segments != ramp_up.segments || part.min_phase_duration != ramp_up.min_phase_duration ||
      part.mesh_tolerance != ramp_up.mesh_tolerance || part.prune_tolerance != ramp_up.prune_tolerance ||
      part.energy_tolerance != ramp_up.energy_tolerance)
    throw InputError(name + ": solved with other settings (segments, minimum phase duration, mesh, prune or energy "
                            "tolerance) than the ramp-up");
}

}  // namespace

TreeMerge merge_tree_parts(const TreeCertificate& ramp_up, const std::vector<TreeMergePart>& parts,
                           const std::vector<std::pair<std::vector<int>, double>>& others) {
  TreeMerge m;
  TreeCertificate& c = m.certificate;
  c = ramp_up;
  c.enumerations.clear();
  c.nodes.clear();
  auto consider = [&c](const Ids& order, double energy) {
    if (!order.empty() && energy < c.incumbent_energy) c.incumbent_order = order, c.incumbent_energy = energy;
  };

  std::set<Ids> open_in_ramp_up;
  for (const CertificateNode& leaf : ramp_up.nodes)
    if (!leaf.closed) open_in_ramp_up.insert(leaf.prefix);
  std::map<Ids, int> part_of;  // an open leaf of the ramp-up -> the part given it
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string name = "part " + std::to_string(i);
    for (const Ids& prefix : parts[i].subtrees) {
      if (!open_in_ramp_up.count(prefix))
        throw InputError(name + ": " + prefix_text(prefix) + " is not an open leaf of the ramp-up");
      if (!part_of.emplace(prefix, static_cast<int>(i)).second)
        throw InputError(name + ": " + prefix_text(prefix) + " is given to part " + std::to_string(part_of[prefix]) +
                         " too");
    }
    if (const TreeCertificate* p = parts[i].certificate) {
      check_same_settings(ramp_up, *p, name);
      if (std::set<Ids>(p->subtrees.begin(), p->subtrees.end()) !=
          std::set<Ids>(parts[i].subtrees.begin(), parts[i].subtrees.end()))
        throw InputError(name + ": its certificate covers other subtrees than the part was given");
      consider(p->incumbent_order, p->incumbent_energy);
    }
  }
  for (const auto& [order, energy] : others) consider(order, energy);

  // Leaves with their enumerations, each enumeration copied once; `origin` is the part a
  // leaf came from or was given to (-1: the ramp-up's own).
  std::map<std::pair<const TreeCertificate*, int>, int> copied;
  std::vector<int> origin;
  auto add = [&](const TreeCertificate& from, const CertificateNode& leaf, int part) {
    CertificateNode node = leaf;
    if (leaf.enumeration >= 0) {
      const auto [it, fresh] = copied.emplace(std::pair{&from, leaf.enumeration}, static_cast<int>(c.enumerations.size()));
      if (fresh) c.enumerations.push_back(from.enumerations[leaf.enumeration]);
      node.enumeration = it->second;
    }
    c.nodes.push_back(std::move(node));
    origin.push_back(part);
  };
  for (const CertificateNode& leaf : ramp_up.nodes) {
    const auto it = leaf.closed ? part_of.end() : part_of.find(leaf.prefix);
    if (it == part_of.end()) {
      add(ramp_up, leaf, -1);
    } else if (!parts[it->second].certificate) {
      add(ramp_up, leaf, it->second);  // not searched: open with the ramp-up's bound
    }
  }
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const TreeCertificate* p = parts[i].certificate;
    if (!p) {
      m.missing_parts.push_back(static_cast<int>(i));
      continue;
    }
    for (const CertificateNode& leaf : p->nodes) {
      bool inside = false;
      for (const Ids& root : p->subtrees) inside = inside || starts_with(leaf.prefix, root);
      if (!inside)
        throw InputError("part " + std::to_string(i) + ": leaf " + prefix_text(leaf.prefix) + " is outside its subtrees");
      add(*p, leaf, static_cast<int>(i));
    }
  }

  // A lower incumbent lowers the pruning level: open leaves may close now.
  const double level = c.incumbent_energy * (1.0 - c.prune_tolerance);
  m.open_leaves_by_part.assign(parts.size(), 0);
  double lower = c.incumbent_energy;
  for (std::size_t k = 0; k < c.nodes.size(); ++k) {
    CertificateNode& leaf = c.nodes[k];
    if (!leaf.closed && leaf.enumeration >= 0 && leaf.bound >= level) leaf.closed = true;
    if (leaf.closed) continue;
    lower = std::min(lower, leaf.bound);
    if (origin[k] >= 0) ++m.open_leaves_by_part[origin[k]];
    else ++m.open_leaves_ramp_up;
  }
  c.lower_bound = lower;
  m.proven = std::isfinite(c.incumbent_energy) &&
             std::none_of(c.nodes.begin(), c.nodes.end(), [](const CertificateNode& n) { return !n.closed; });
  m.gap = relative_gap(c.incumbent_energy, lower);
  return m;
}

}  // namespace multigoal
