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

NeighboursByLength::NeighboursByLength(const std::vector<int>& order, const std::vector<OrderMove>& moves,
                                       const PathLength& path_length)
    : order_(order), moves_(moves), seen_({order}) {
  const std::vector<int> indices = path_length.indices(order);
  length_ = path_length(order);
  ranked_.reserve(moves.size());
  for (std::size_t i = 0; i < moves.size(); ++i)
    ranked_.emplace_back(path_length.move_delta(indices, moves[i]), static_cast<int>(i));
  // The searches ask for a few hundred of a step's N^2 moves, and selecting those from all
  // of them was most of a step's cost: a sample's quantile splits off the moves at or
  // below it (about kFirstPart of them), which are ranked first. Whatever the split, each
  // side is sorted in full before the next, so the order is the full sort's.
  constexpr std::size_t kFirstPart = 1024, kSample = 2048;
  if (ranked_.size() >= 8 * kFirstPart) {
    std::vector<double> sample;
    sample.reserve(kSample);
    const std::size_t stride = ranked_.size() / kSample;
    for (std::size_t i = 0; i < ranked_.size() && sample.size() < kSample; i += stride) sample.push_back(ranked_[i].first);
    const std::size_t rank = kFirstPart * sample.size() / ranked_.size();
    std::nth_element(sample.begin(), sample.begin() + rank, sample.end());
    const double threshold = sample[rank];
    part_ = static_cast<std::size_t>(
        std::partition(ranked_.begin(), ranked_.end(), [threshold](const auto& r) { return r.first <= threshold; }) -
        ranked_.begin());
  } else {
    part_ = ranked_.size();
  }
}

// Sorts the next block of ranked_ (twice the last, at least 256) within the part it is
// in. (delta, index) pairs are distinct, so the order is the full sort's.
void NeighboursByLength::sort_more() {
  if (sorted_ == part_) part_ = ranked_.size();  // the first part used up: the rest
  const std::size_t end = std::min(part_, sorted_ + std::max<std::size_t>(256, sorted_));
  if (end < part_) std::nth_element(ranked_.begin() + sorted_, ranked_.begin() + end, ranked_.begin() + part_);
  std::sort(ranked_.begin() + sorted_, ranked_.begin() + end);
  sorted_ = end;
}

}  // namespace multigoal
