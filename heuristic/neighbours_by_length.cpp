#include "heuristic/neighbours_by_length.hpp"

namespace multigoal {

std::vector<Neighbour> distinct_neighbours(const std::vector<int>& order, const NeighbourhoodOptions& hood) {
  std::vector<Neighbour> out;
  std::unordered_set<std::vector<int>, OrderHash> seen = {order};
  for (const OrderMove& m : enumerate_moves(static_cast<int>(order.size()), hood)) {
    std::vector<int> next = apply_move(order, m);
    if (seen.insert(next).second) out.push_back({std::move(next), m});
  }
  return out;
}

}  // namespace multigoal
