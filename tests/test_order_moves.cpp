// Order moves (heuristic/order_moves.hpp): every move of every kind turns an order into
// a permutation of it; the neighbourhood sizes equal their closed forms; each kind does
// what its description says, checked against a direct construction; what a move adds to
// the path length equals the change of the moved order's length; random double bridges
// are reproducible and valid.

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "heuristic/candidate_orders.hpp"
#include "heuristic/neighbours_by_length.hpp"
#include "heuristic/order_moves.hpp"
#include "model/instance.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

std::vector<int> ids(int n) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 101);  // ids are not positions
  return order;
}

bool is_permutation_of(const std::vector<int>& a, const std::vector<int>& b) {
  return a.size() == b.size() && std::is_permutation(a.begin(), a.end(), b.begin());
}

long long choose2(int n) { return static_cast<long long>(n) * (n - 1) / 2; }

TEST(OrderMoves, EveryMoveOfEveryKindGivesAPermutationThatDiffers) {
  for (int n = 2; n <= 9; ++n) {
    const std::vector<int> order = ids(n);
    for (const OrderMove& m : enumerate_moves(n, NeighbourhoodOptions{})) {
      const std::vector<int> out = apply_move(order, m);
      EXPECT_TRUE(is_permutation_of(out, order)) << m.describe() << " n=" << n;
      EXPECT_NE(out, order) << m.describe() << " n=" << n << " changes nothing";
    }
  }
}

TEST(OrderMoves, NeighbourhoodSizesEqualTheClosedForms) {
  for (int n = 1; n <= 12; ++n) {
    NeighbourhoodOptions only;
    only.reversals = true, only.run_moves = false, only.swaps = false;
    EXPECT_EQ(static_cast<long long>(enumerate_moves(n, only).size()), choose2(n)) << "2-opt n=" << n;
    only.reversals = false, only.swaps = true;
    EXPECT_EQ(static_cast<long long>(enumerate_moves(n, only).size()), choose2(n)) << "swap n=" << n;
    only.swaps = false, only.run_moves = true;
    for (int max_run = 1; max_run <= 3; ++max_run) {
      only.max_run = max_run;
      long long expected = 0;
      for (int L = 1; L <= max_run && L < n; ++L) expected += (L == 1 ? 1 : 2) * (n - L + 1) * (n - L);
      EXPECT_EQ(static_cast<long long>(enumerate_moves(n, only).size()), expected)
          << "or-opt n=" << n << " max_run=" << max_run;
    }
  }
}

// Counted independently: the distinct permutations a neighbourhood reaches, against a
// brute force over all permutations of a 6-element order, classified by what they are.
TEST(OrderMoves, ReachedPermutationsMatchABruteForceClassification) {
  const int n = 6;
  const std::vector<int> order = ids(n);
  std::set<std::vector<int>> reversal, swap, run;
  NeighbourhoodOptions o;
  for (const OrderMove& m : enumerate_moves(n, o)) {
    const auto out = apply_move(order, m);
    (m.kind == MoveKind::Reversal ? reversal : m.kind == MoveKind::Swap ? swap : run).insert(out);
  }
  std::set<std::vector<int>> expect_reversal, expect_swap, expect_run;
  std::vector<int> p = order;
  do {
    if (p == order) continue;
    // A reversal: p equals order with one contiguous block reversed.
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        std::vector<int> q = order;
        std::reverse(q.begin() + a, q.begin() + b + 1);
        if (q == p) expect_reversal.insert(p);
      }
    // A swap: exactly two positions differ.
    int differ = 0;
    for (int i = 0; i < n; ++i) differ += p[i] != order[i];
    if (differ == 2) expect_swap.insert(p);
    // A run move: removing some block of 1..3 from order and from p leaves the same
    // rest, and the block appears in p contiguously, forwards or backwards.
    for (int a = 0; a < n; ++a)
      for (int L = 1; L <= 3 && a + L <= n; ++L) {
        std::vector<int> block(order.begin() + a, order.begin() + a + L), rest = order;
        rest.erase(rest.begin() + a, rest.begin() + a + L);
        for (int c = 0; c + L <= n; ++c) {
          std::vector<int> pb(p.begin() + c, p.begin() + c + L), prest = p;
          prest.erase(prest.begin() + c, prest.begin() + c + L);
          std::vector<int> rb = block;
          std::reverse(rb.begin(), rb.end());
          // c == a would put the block back where it was (a reversal in place).
          if (c != a && prest == rest && (pb == block || (L > 1 && pb == rb))) expect_run.insert(p);
        }
      }
  } while (std::next_permutation(p.begin(), p.end()));
  EXPECT_EQ(reversal, expect_reversal);
  EXPECT_EQ(swap, expect_swap);
  EXPECT_EQ(run, expect_run);
}

TEST(OrderMoves, EachKindMatchesItsDescription) {
  const std::vector<int> o = {1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(apply_move(o, {MoveKind::Reversal, 1, 4, 0, false}), (std::vector<int>{1, 5, 4, 3, 2, 6, 7}));
  EXPECT_EQ(apply_move(o, {MoveKind::Swap, 0, 6, 0, false}), (std::vector<int>{7, 2, 3, 4, 5, 6, 1}));
  // Run 2..3 = {3, 4} out leaves {1, 2, 5, 6, 7}; in front of position 4 (the 7).
  EXPECT_EQ(apply_move(o, {MoveKind::RunMove, 2, 3, 4, false}), (std::vector<int>{1, 2, 5, 6, 3, 4, 7}));
  EXPECT_EQ(apply_move(o, {MoveKind::RunMove, 2, 3, 4, true}), (std::vector<int>{1, 2, 5, 6, 4, 3, 7}));
  EXPECT_EQ(apply_move(o, {MoveKind::RunMove, 6, 6, 0, false}), (std::vector<int>{7, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(apply_move(o, {MoveKind::RunMove, 0, 0, 6, false}), (std::vector<int>{2, 3, 4, 5, 6, 7, 1}));
  // P = {1}, Q = {2, 3}, R = {4, 5, 6}, T = {7}.
  EXPECT_EQ(apply_move(o, {MoveKind::DoubleBridge, 1, 3, 6, false}), (std::vector<int>{1, 4, 5, 6, 2, 3, 7}));
}

// The length a move adds, from the hops it changes, against the path length of the
// order apply_move builds, for every move of every kind of a 9-waypoint order; and the
// ranking by it visits every distinct neighbour once, shortest path first.
TEST(OrderMoves, MoveDeltaIsTheChangeOfTheMovedOrdersPathLength) {
  const Instance in = test_support::random_instance(5, 9);
  const PathLength length(in);
  const std::vector<int> order = {7, 3, 9, 1, 4, 8, 2, 6, 5};
  const double base = length(order);
  const std::vector<int> indices = length.indices(order);
  NeighbourhoodOptions all;
  const std::vector<OrderMove> moves = enumerate_moves(static_cast<int>(order.size()), all);
  for (const OrderMove& m : moves)
    EXPECT_NEAR(base + length.move_delta(indices, m), length(apply_move(order, m)), 1e-12 * base) << m.describe();
  NeighboursByLength ranked(order, moves, length);
  double previous = 0.0;
  int count = 0;
  while (const auto next = ranked.next()) {
    EXPECT_NEAR(next->length, length(next->order), 1e-12 * base);
    EXPECT_GE(next->length, previous - 1e-12 * base);
    previous = next->length;
    ++count;
  }
  EXPECT_EQ(count, static_cast<int>(distinct_neighbours(order, all).size()));
  OrderMove bridge;
  bridge.kind = MoveKind::DoubleBridge;
  EXPECT_THROW(length.move_delta(indices, bridge), std::invalid_argument);
}

// Past a few thousand moves the ranking sorts the shortest part first (a sample's quantile
// splits it off): the neighbours still come in the order of a full sort of every move by
// (length added, enumeration index), through the split and to the last one.
TEST(OrderMoves, TheRankingOfManyMovesIsTheFullSortsOrder) {
  const Instance in = test_support::random_instance(11, 45);
  const PathLength length(in);
  std::vector<int> order;
  for (const Waypoint& w : in.waypoints) order.push_back(w.id);
  std::swap(order[3], order[30]);
  const std::vector<OrderMove> moves = enumerate_moves(static_cast<int>(order.size()), NeighbourhoodOptions{});
  ASSERT_GT(moves.size(), 8192u);  // enough to be split
  const std::vector<int> indices = length.indices(order);
  std::vector<std::pair<double, int>> full;
  for (std::size_t i = 0; i < moves.size(); ++i) full.push_back({length.move_delta(indices, moves[i]), static_cast<int>(i)});
  std::sort(full.begin(), full.end());
  std::vector<std::vector<int>> expected;
  std::set<std::vector<int>> seen = {order};
  for (const auto& [delta, i] : full) {
    std::vector<int> next = apply_move(order, moves[i]);
    if (seen.insert(next).second) expected.push_back(std::move(next));
  }
  NeighboursByLength ranked(order, moves, length);
  std::size_t k = 0;
  while (const auto next = ranked.next()) {
    ASSERT_LT(k, expected.size());
    ASSERT_EQ(next->order, expected[k]) << "neighbour " << k;
    ++k;
  }
  EXPECT_EQ(k, expected.size());
}

TEST(OrderMoves, MovesThatDoNotFitAreRefused) {
  const std::vector<int> o = {1, 2, 3, 4};
  EXPECT_THROW(apply_move(o, {MoveKind::Reversal, 2, 2, 0, false}), std::invalid_argument);
  EXPECT_THROW(apply_move(o, {MoveKind::Swap, 1, 4, 0, false}), std::invalid_argument);
  EXPECT_THROW(apply_move(o, {MoveKind::RunMove, 1, 2, 1, false}), std::invalid_argument);  // back in place
  EXPECT_THROW(apply_move(o, {MoveKind::RunMove, 1, 2, 3, false}), std::invalid_argument);  // rest has 2
  EXPECT_THROW(apply_move(o, {MoveKind::DoubleBridge, 0, 2, 2, false}), std::invalid_argument);
}

TEST(OrderMoves, RandomDoubleBridgesAreValidAndReproducible) {
  SplitMix64 a(42), b(42);
  const std::vector<int> order = ids(10);
  std::map<int, int> first_cut;
  for (int i = 0; i < 2000; ++i) {
    const OrderMove m = random_double_bridge(10, a), m2 = random_double_bridge(10, b);
    EXPECT_EQ(m.describe(), m2.describe());
    ASSERT_TRUE(0 <= m.a && m.a < m.b && m.b < m.c && m.c <= 10) << m.describe();
    const auto out = apply_move(order, m);
    EXPECT_TRUE(is_permutation_of(out, order));
    EXPECT_NE(out, order);
    ++first_cut[m.a];
  }
  // Every possible first cut 0..8 occurs.
  EXPECT_EQ(first_cut.size(), 9u);
  EXPECT_THROW(random_double_bridge(2, a), std::invalid_argument);
}

TEST(OrderMoves, OptionsAreValidated) {
  NeighbourhoodOptions o;
  o.max_run = 4;
  EXPECT_THROW(o.validate(), InputError);
  o.max_run = 2;
  o.reversals = o.run_moves = o.swaps = false;
  EXPECT_THROW(o.validate(), InputError);
  o.swaps = true;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace multigoal
