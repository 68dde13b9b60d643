#pragma once
// How large a search tree is, from the part searched so far: the tree-weight estimate (as
// in SCIP's tree-size estimation, with the weight of a node the chance that a descent from
// the root choosing one child uniformly at each node reaches it: 2^-depth in a binary
// tree). The closed leaves' weights sum to the share of the tree done; a finished tree's
// to 1. Extrapolated, nodes so far / share done. In a best-first search the open part is
// the deep, hard one, so this is a low estimate early; the share's trend over a run says
// more than one value.

#include <cstddef>
#include <optional>

namespace multigoal {

class TreeSizeEstimate {
 public:
  // A node the search closed without children (pruned, solved exactly, infeasible), of
  // weight `probability`.
  void add_leaf(double probability) {
    weight_ += probability;
    ++leaves_;
  }
  // The share of the tree closed: 1 for a finished tree.
  double covered() const { return weight_; }
  // The estimated number of nodes of the whole tree, from `nodes` so far; none before the
  // first leaf.
  std::optional<double> nodes(double nodes_so_far) const {
    if (leaves_ == 0 || weight_ <= 0) return std::nullopt;
    return nodes_so_far / weight_;
  }
  long leaves() const { return leaves_; }

 private:
  double weight_ = 0.0;
  long leaves_ = 0;
};

// A child's weight from its parent's, for a node with `children` children.
inline double child_probability(double parent_probability, int children) { return parent_probability / children; }

// The weight of a next-visit node with `depth` visits fixed, of `n` waypoints (each level
// has one child per waypoint left): the share of all orders that begin with its prefix.
inline double prefix_probability(std::size_t depth, int n) {
  double w = 1.0;
  for (std::size_t k = 0; k < depth; ++k) w = child_probability(w, n - static_cast<int>(k));
  return w;
}

}  // namespace multigoal
