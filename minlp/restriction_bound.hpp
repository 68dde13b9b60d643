#pragma once
// The restriction bound of the branch-and-bound (docs/branch-and-bound.md): a tree
// searched first on the instance restricted to R of its waypoints bounds every node of
// the full tree. A full order visits the waypoints of R in some order, and its motion is
// feasible for that restricted order's fixed-order problem (the phases between two
// waypoints of R merged), so its energy is at least that problem's optimum. For a full
// node of prefix P, every completion restricts to a restricted order beginning with P's
// waypoints of R in P's order, Q; the restricted tree's leaves partition its orders, each
// bounded, so the least bound of the leaves compatible with Q (the leaf Q extends, or the
// leaves extending Q) bounds the full node. At the root it is the restricted tree's own
// lower bound; deeper, its leaves below Q.

#include <map>
#include <vector>

#include "minlp/tree_certificate.hpp"
#include "model/instance.hpp"
#include "solve/energy_surrogate.hpp"

namespace multigoal {

// R of the waypoints (ids) to keep: backward elimination from `order` (a good order of
// the instance), each step dropping the waypoint whose removal lowers least the energy
// surrogate of `order` restricted to the waypoints kept. Such a restriction keeps most of
// the order's energy, which its optimum, free to reorder them, can still lose.
std::vector<int> choose_restriction(const Instance& instance, const std::vector<int>& order, int size,
                                    const SurrogateOptions& surrogate);

class RestrictionBound {
 public:
  // From the certificate of the restricted tree (its leaves and their bounds).
  explicit RestrictionBound(const TreeCertificate& restricted);

  // A lower bound of every completion of a full node with prefix `prefix` (ids of the
  // full instance, in visit order); -inf when the restricted tree bounds nothing there.
  double at(const std::vector<int>& prefix) const;
  const std::vector<int>& waypoints() const { return waypoints_; }  // R, ascending ids
  double root() const { return at({}); }

 private:
  std::vector<int> waypoints_;
  std::map<std::vector<int>, double> leaf_;   // leaf prefix -> its bound
  std::map<std::vector<int>, double> inner_;  // proper prefix of a leaf -> least bound below it
};

}  // namespace multigoal
