#pragma once
// Neighbours of a visit order ranked by workspace path length, the local searches' cheap
// first filter: the path lengths of one instance tabulated once, the distinct neighbours of
// an order, and the neighbours shortest path first, each built only when asked for.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "heuristic/order_moves.hpp"
#include "model/instance.hpp"

namespace multigoal {

// Workspace path lengths of orders of one instance. The local searches rank every
// neighbour of every step by it, so the distances are tabulated once (each by the same
// hypot as before, summed in the same order: the same lengths to the bit).
class PathLength {
 public:
  explicit PathLength(const Instance& instance) {
    std::vector<Vec2> points = {instance.start};  // 0: start, 1..N: waypoints, N + 1: goal
    for (const Waypoint& w : instance.waypoints) {
      index_of_id_[w.id] = static_cast<int>(points.size());
      points.push_back(w.p);
    }
    points.push_back(instance.goal);
    size_ = static_cast<int>(points.size());
    distance_.resize(size_ * size_);
    for (int a = 0; a < size_; ++a)
      for (int b = 0; b < size_; ++b)
        distance_[a * size_ + b] = std::hypot(points[b][0] - points[a][0], points[b][1] - points[a][1]);
  }
  double operator()(const std::vector<int>& order) const {
    double length = 0.0;
    int previous = 0;
    for (int id : order) {
      const int here = index_of_id_.at(id);
      length += distance_[previous * size_ + here];
      previous = here;
    }
    return length + distance_[previous * size_ + size_ - 1];
  }
  // The table's index of each visit of `order`, for move_delta: entry k + 1 for position
  // k, with the start's before the first and the goal's after the last, so that a move's
  // hops at the ends need no test.
  std::vector<int> indices(const std::vector<int>& order) const {
    std::vector<int> out = {0};
    out.reserve(order.size() + 2);
    for (int id : order) out.push_back(index_of_id_.at(id));
    out.push_back(size_ - 1);
    return out;
  }
  // What apply_move(order, move) adds to the length of `order`, from the few hops the move
  // changes (Reversal, RunMove and Swap; the distances are symmetric): O(1) a move, where
  // summing the moved order was O(N), for the N^2 moves of a step. `indices` = indices(order).
  double move_delta(const std::vector<int>& indices, const OrderMove& move) const {
    // Table index of position k in -1..n: the start before the first, the goal after the last.
    const int* const at_ = indices.data() + 1;
    auto at = [at_](int k) { return at_[k]; };
    auto d = [&](int x, int y) { return distance_[x * size_ + y]; };
    const int a = move.a, b = move.b;
    switch (move.kind) {
      case MoveKind::Reversal:
        return d(at(a - 1), at(b)) + d(at(a), at(b + 1)) - d(at(a - 1), at(a)) - d(at(b), at(b + 1));
      case MoveKind::Swap:
        if (b == a + 1)
          return d(at(a - 1), at(b)) + d(at(a), at(b + 1)) - d(at(a - 1), at(a)) - d(at(b), at(b + 1));
        return d(at(a - 1), at(b)) + d(at(b), at(a + 1)) + d(at(b - 1), at(a)) + d(at(a), at(b + 1)) -
               d(at(a - 1), at(a)) - d(at(a), at(a + 1)) - d(at(b - 1), at(b)) - d(at(b), at(b + 1));
      case MoveKind::RunMove: {
        const int run = b - a + 1;
        // Position k of the order without the run, the start and the goal at its ends.
        auto rest = [&](int k) { return at(k < a ? k : k + run); };
        const int first = move.reversed ? at(b) : at(a), last = move.reversed ? at(a) : at(b);
        const int before = rest(move.c - 1), after = rest(move.c);
        return d(at(a - 1), at(b + 1)) - d(at(a - 1), at(a)) - d(at(b), at(b + 1)) + d(before, first) +
               d(last, after) - d(before, after);
      }
      case MoveKind::DoubleBridge: break;
    }
    throw std::invalid_argument("PathLength::move_delta: not a neighbourhood move");
  }

 private:
  std::unordered_map<int, int> index_of_id_;
  int size_ = 0;
  std::vector<double> distance_;  // size_ x size_
};

struct OrderHash {
  std::size_t operator()(const std::vector<int>& order) const {
    std::size_t h = order.size();
    for (int id : order) h ^= std::hash<int>()(id) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
};

struct Neighbour {
  std::vector<int> order;
  OrderMove move;
};

// The distinct neighbours of `order` (without itself), in enumeration order.
std::vector<Neighbour> distinct_neighbours(const std::vector<int>& order, const NeighbourhoodOptions& hood);

// The distinct neighbours of `order` (not itself), shortest path first, ties in
// enumeration order. Every move is ranked by what it adds to the path length (move_delta,
// a few hops each, so that a step costs O(N^2) and not O(N^3)); a neighbour is built, and
// checked for a repeat, only when next() is asked for it, as the searches use a few of the
// thousands a step has.
class NeighboursByLength {
 public:
  struct Ranked {
    std::vector<int> order;
    OrderMove move;
    double length;
  };
  NeighboursByLength(const std::vector<int>& order, const std::vector<OrderMove>& moves,
                     const PathLength& path_length);
  std::optional<Ranked> next() {
    while (next_ < ranked_.size()) {
      if (next_ == sorted_) sort_more();
      const auto [delta, i] = ranked_[next_++];
      std::vector<int> neighbour = apply_move(order_, moves_[i]);
      if (seen_.insert(neighbour).second) return Ranked{std::move(neighbour), moves_[i], length_ + delta};
    }
    return std::nullopt;
  }

 private:
  void sort_more();

  const std::vector<int> order_;  // a copy: a search moves on from the order it ranked
  const std::vector<OrderMove>& moves_;
  double length_ = 0.0;                         // of order_
  std::vector<std::pair<double, int>> ranked_;  // (length added, move index)
  std::size_t next_ = 0, sorted_ = 0;  // ranked_[0, sorted_) is in its final order
  std::size_t part_ = 0;  // ranked_[0, part_) holds only moves shorter than those after it
  std::unordered_set<std::vector<int>, OrderHash> seen_;
};

}  // namespace multigoal
