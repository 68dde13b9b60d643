#pragma once
// Moves between visit orders for the local search (heuristic/local_search.hpp): the
// neighbourhoods (2-opt reversal, or-opt run moves, swaps) and the perturbation of the
// iterated local search (double bridge). A move is a description (kind and positions),
// applied to an order to give the neighbouring permutation; the description is what the
// result log records.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "heuristic/candidate_orders.hpp"  // SplitMix64

namespace multigoal {

enum class MoveKind { Reversal, RunMove, Swap, DoubleBridge };

const char* to_string(MoveKind kind);

// Positions are 0-based indices into the order (not waypoint ids).
// - Reversal:     order[a..b] reversed, a < b ("2-opt").
// - RunMove:      the run order[a..b] taken out and put back in front of the element at
//                 position c of the remaining order (c = its length: at the end), c != a,
//                 backwards when `reversed` ("or-opt").
// - Swap:         order[a] and order[b] exchanged, a < b.
// - DoubleBridge: the order cut into P Q R T with Q = [a, b), R = [b, c), 0 <= a < b < c
//                 <= size, becomes P R Q T.
struct OrderMove {
  MoveKind kind = MoveKind::Reversal;
  int a = 0, b = 0, c = 0;
  bool reversed = false;

  std::string describe() const;  // e.g. "2-opt 3..7", "or-opt 4..5 to 9 reversed", "swap 2 8"
  nlohmann::json to_json() const;
};

// The permutation the move makes of `order`. Throws std::invalid_argument when the
// positions do not fit the order.
std::vector<int> apply_move(const std::vector<int>& order, const OrderMove& move);

struct NeighbourhoodOptions {
  bool reversals = true;  // 2-opt
  bool run_moves = true;  // or-opt
  bool swaps = true;
  int max_run = 3;        // longest run an or-opt move carries, 1..3

  void validate() const;  // throws InputError naming the option
};
// The moves as one list ("2opt,oropt,swap": any non-empty subset) and max_run.
const OptionTable<NeighbourhoodOptions>& neighbourhood_option_table();

// Every move of the enabled kinds on an order of n visits: C(n, 2) reversals, for each
// run length L <= max_run (n - L + 1) (n - L) run moves, twice that for L >= 2 (both
// directions), and C(n, 2) swaps. Different moves may give the same permutation.
std::vector<OrderMove> enumerate_moves(int n, const NeighbourhoodOptions& options);

// A random double bridge on an order of n >= 3 visits, drawn from `rng`.
OrderMove random_double_bridge(int n, SplitMix64& rng);

}  // namespace multigoal
