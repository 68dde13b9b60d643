#include "minlp/restriction_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/infinity.hpp"

namespace multigoal {

std::vector<int> choose_restriction(const Instance& instance, const std::vector<int>& order, int size,
                                    const SurrogateOptions& surrogate) {
  std::vector<int> kept = order;
  while (static_cast<int>(kept.size()) > size) {
    std::size_t best_at = 0;
    double best_energy = -kInf;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      std::vector<int> without = kept;
      without.erase(without.begin() + static_cast<std::ptrdiff_t>(i));
      const SurrogateEstimate e = estimate_energy(instance_restricted_to(instance, without), without, surrogate);
      const double energy = std::isfinite(e.energy) ? e.energy : -kInf;
      if (energy > best_energy) best_energy = energy, best_at = i;
    }
    kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(best_at));
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

RestrictionBound::RestrictionBound(const TreeCertificate& restricted) {
  for (const Waypoint& w : restricted.instance.waypoints) waypoints_.push_back(w.id);
  std::sort(waypoints_.begin(), waypoints_.end());
  for (const CertificateNode& leaf : restricted.nodes) {
    leaf_[leaf.prefix] = leaf.bound;
    for (std::size_t k = 0; k < leaf.prefix.size(); ++k) {
      const std::vector<int> inner(leaf.prefix.begin(), leaf.prefix.begin() + static_cast<std::ptrdiff_t>(k));
      auto [it, inserted] = inner_.try_emplace(inner, leaf.bound);
      if (!inserted) it->second = std::min(it->second, leaf.bound);
    }
  }
}

double RestrictionBound::at(const std::vector<int>& prefix) const {
  std::vector<int> q;
  for (int id : prefix)
    if (std::binary_search(waypoints_.begin(), waypoints_.end(), id)) q.push_back(id);
  // The leaf q extends (at most one: the leaves' prefixes do not nest), else the leaves below q.
  for (std::size_t k = 0; k <= q.size(); ++k) {
    const auto it = leaf_.find(std::vector<int>(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(k)));
    if (it != leaf_.end()) return it->second;
  }
  const auto it = inner_.find(q);
  return it != inner_.end() ? it->second : -kInf;
}

}  // namespace multigoal
