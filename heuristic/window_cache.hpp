#pragma once
// Optimised windows of the windowed estimate (windowed_surrogate.hpp) kept from one base
// to the next of a surrogate search. A step's base differs from the last one by the hops
// of one move, so most of the windows its neighbours open are windows met before: the
// same stops in them and the same base stops around their ends, which set the end
// velocities up to what decays over a few knots. A window keeps its energy and its time;
// under another base's price of time its cost is taken as energy + price * time, the
// first-order change of its optimum (the derivative of the optimum in the price is the
// time). Bounded: emptied when full.

#include <cstddef>
#include <unordered_map>
#include <vector>

#include "heuristic/neighbours_by_length.hpp"  // OrderHash

namespace multigoal {

class WindowCache {
 public:
  struct Window {
    double energy, time;
  };
  explicit WindowCache(std::size_t capacity = std::size_t{1} << 18) : capacity_(capacity) {}

  const Window* find(const std::vector<int>& key) const;  // nullptr when not kept
  void keep(std::vector<int> key, Window window);
  long long hits() const { return hits_; }
  long long misses() const { return misses_; }

 private:
  std::size_t capacity_;
  std::unordered_map<std::vector<int>, Window, OrderHash> windows_;
  mutable long long hits_ = 0, misses_ = 0;
};

}  // namespace multigoal
