#pragma once
// How large a search tree is, estimated from the part searched so far: the weighted
// backtrack estimator of Kilby, Slaney, Thiebaux and Walsh (AAAI 2006). A descent from
// the root that picks one child uniformly at each node ends at a leaf l with probability
// p(l), and Knuth's estimate from it, K(l) = 1 + b0 + b0 b1 + ... (b_i the branching
// factors met), is an unbiased estimate of the number of nodes. Over the leaves closed so
// far the estimate is sum p(l) K(l) / sum p(l). The leaves of a finished tree have
// p summing to 1, so there it is the tree's exact size: what the tests check.

#include <optional>

namespace multigoal {

class TreeSizeEstimate {
 public:
  // A node the search closed without children (pruned, solved exactly, infeasible).
  void add_leaf(double probability, double knuth) {
    weight_ += probability;
    weighted_size_ += probability * knuth;
    ++leaves_;
  }
  // The estimated number of nodes of the whole tree; none before the first leaf.
  std::optional<double> nodes() const {
    if (leaves_ == 0 || weight_ <= 0) return std::nullopt;
    return weighted_size_ / weight_;
  }
  long leaves() const { return leaves_; }
  // The share of the descents' probability that ended in a closed leaf: 1 for a finished tree.
  double covered() const { return weight_; }

 private:
  double weight_ = 0.0;
  double weighted_size_ = 0.0;
  long leaves_ = 0;
};

// A child's descent statistics from its parent's, for a node with `children` children.
inline double child_probability(double parent_probability, int children) { return parent_probability / children; }
inline double child_knuth(double parent_knuth, double child_probability) { return parent_knuth + 1.0 / child_probability; }

}  // namespace multigoal
