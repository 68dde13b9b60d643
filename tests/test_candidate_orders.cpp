// Steps 1-5 of the paper's multi-start: segments, biased selections and joins, ranking.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "heuristic/candidate_orders.hpp"

namespace multigoal {
namespace {

constexpr double kPi = 3.14159265358979323846;

Instance paper_instance(const std::string& name) {
  return load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/" + name + ".json");
}

// Waypoints get ids 1, 2, ... in the order given. All points used here are within
// reach of the default arm (0 < |p| < 2), though nothing in this file needs it.
Instance make_instance(const std::vector<Vec2>& points, Vec2 start = {1.5, 0.0}, Vec2 goal = {0.0, 1.5}) {
  Instance in;
  in.name = "hand-made";
  in.start = start;
  in.goal = goal;
  in.t_final = 4.0;
  for (std::size_t k = 0; k < points.size(); ++k) in.waypoints.push_back({static_cast<int>(k) + 1, points[k]});
  return in;
}

// Segments as lists of waypoint ids (in their order along the line).
std::vector<std::vector<int>> segment_ids(const Instance& in, double tolerance_deg = 0.0) {
  std::vector<std::vector<int>> out;
  for (const Segment& s : find_segments(in, tolerance_deg)) {
    std::vector<int> ids;
    for (int m : s.members) ids.push_back(in.waypoints[m].id);
    out.push_back(ids);
  }
  return out;
}

std::set<std::vector<int>> as_sorted_sets(const std::vector<std::vector<int>>& lists) {
  std::set<std::vector<int>> out;
  for (std::vector<int> l : lists) {
    std::sort(l.begin(), l.end());
    out.insert(l);
  }
  return out;
}

// Whether `members` occupy consecutive positions of `order`, in either direction.
bool contiguous(const std::vector<int>& order, const std::vector<int>& members) {
  auto first = std::find(order.begin(), order.end(), members.front());
  if (first == order.end()) return false;
  const std::size_t at = first - order.begin();
  const std::size_t m = members.size();
  bool forward = at + m <= order.size(), backward = at + 1 >= m;
  for (std::size_t k = 0; k < m; ++k) {
    forward = forward && order[at + k] == members[k];
    backward = backward && order[at - k] == members[k];
  }
  return forward || backward;
}

bool is_permutation_of_ids(const Instance& in, const std::vector<int>& order) {
  std::vector<int> ids;
  for (const Waypoint& w : in.waypoints) ids.push_back(w.id);
  return std::is_permutation(order.begin(), order.end(), ids.begin(), ids.end());
}

// Rank (1-based) of `order` among the candidates, 0 when absent.
int rank_of(const std::vector<CandidateOrder>& candidates, const std::vector<int>& order) {
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (candidates[k].order == order) return static_cast<int>(k) + 1;
  return 0;
}

const char* const kPaperInstances[] = {"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12", "LAT-18"};

// ---------------------------------------------------------------- random numbers

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // The first outputs of the reference splitmix64 for seed 0.
  SplitMix64 rng(0);
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(rng.next(), 0x06C45D188009454FULL);
}

TEST(SplitMix64, UniformIsStrictlyInsideTheUnitInterval) {
  SplitMix64 rng(7);
  double sum = 0.0;
  const int draws = 100000;
  for (int k = 0; k < draws; ++k) {
    const double u = rng.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Mean of U(0,1): standard error 1/sqrt(12 * draws) ~ 9e-4.
  EXPECT_NEAR(sum / draws, 0.5, 5 * 9.2e-4);
}

TEST(BiasedPosition, BetaOneAlwaysPicksTheTop) {
  SplitMix64 rng(1);
  for (int k = 0; k < 1000; ++k) EXPECT_EQ(biased_position(1.0, 17, rng), 0);
}

TEST(BiasedPosition, StaysInRangeAndOneItemGivesZero) {
  SplitMix64 rng(2);
  for (int k = 0; k < 10000; ++k) {
    const int p = biased_position(0.05, 7, rng);
    ASSERT_GE(p, 0);
    ASSERT_LT(p, 7);
    ASSERT_EQ(biased_position(0.3, 1, rng), 0);
  }
}

TEST(BiasedPosition, FrequenciesFollowTheGeometricLaw) {
  // With the wrap-around mod n, P(k) = beta (1-beta)^k / (1 - (1-beta)^n). Counts are
  // binomial: allow 5 standard deviations sqrt(N p (1-p)).
  const double beta = 0.25;
  const int n = 50, draws = 200000;
  SplitMix64 rng(12345);
  std::vector<int> count(n, 0);
  for (int k = 0; k < draws; ++k) ++count[biased_position(beta, n, rng)];
  const double wrap = 1.0 - std::pow(1.0 - beta, n);
  for (int k = 0; k < 8; ++k) {
    const double p = beta * std::pow(1.0 - beta, k) / wrap;
    const double expected = draws * p, sigma = std::sqrt(draws * p * (1.0 - p));
    EXPECT_NEAR(count[k], expected, 5 * sigma) << "position " << k;
  }
}

TEST(BiasedPosition, RejectsBadArguments) {
  SplitMix64 rng(3);
  EXPECT_THROW(biased_position(0.0, 5, rng), std::invalid_argument);
  EXPECT_THROW(biased_position(1.5, 5, rng), std::invalid_argument);
  EXPECT_THROW(biased_position(0.5, 0, rng), std::invalid_argument);
}

// ---------------------------------------------------------------- turning angle

TEST(TurningAngle, KnownPaths) {
  // start (0,0) -> (1,0) -> goal (2,0): straight.
  const Instance straight = make_instance({{1.0, 0.0}}, {0.0, 0.0}, {2.0, 0.0});
  EXPECT_NEAR(total_turning_angle(straight, {1}), 0.0, 1e-15);
  // start (0,0) -> (1,0) -> goal (1,1): a square corner.
  const Instance corner = make_instance({{1.0, 0.0}}, {0.0, 0.0}, {1.0, 1.0});
  EXPECT_NEAR(total_turning_angle(corner, {1}), kPi / 2, 1e-15);
  // start (0,0) -> (1,0) -> goal (0.5,0): a reversal.
  const Instance reversal = make_instance({{1.0, 0.0}}, {0.0, 0.0}, {0.5, 0.0});
  EXPECT_NEAR(total_turning_angle(reversal, {1}), kPi, 1e-15);
  // Two corners of a square: pi/2 each.
  const Instance square = make_instance({{1.0, 0.0}, {1.0, 1.0}}, {0.0, 0.0}, {0.0, 1.0});
  EXPECT_NEAR(total_turning_angle(square, {1, 2}), kPi, 1e-15);
  EXPECT_THROW(total_turning_angle(square, {1, 9}), InputError);
}

// ---------------------------------------------------------------- step 1: segments

TEST(FindSegments, ExactlyCollinearPointsFormOneSortedSegment) {
  // Four points on y = x + 0.1, given out of order, and one point well off it.
  const Instance in = make_instance({{0.6, 0.7}, {0.2, 0.3}, {0.8, 0.9}, {0.4, 0.5}, {0.5, 1.2}});
  const auto segments = segment_ids(in);
  ASSERT_EQ(segments.size(), 1u);
  // Sorted along the line, starting from the end with the lower index (id 2 before 3).
  EXPECT_EQ(segments[0], (std::vector<int>{2, 4, 1, 3}));
}

TEST(FindSegments, SlackSeparatesRoundingFromRealOffsets) {
  // (0.5, 0.5 + 1e-6) turns the path (0.2,0.5) -> it -> (0.8,0.5) by ~7e-6 rad, below the
  // 1e-4 rad slack; (0.5, 0.5 + 1e-4) turns it by ~7e-4 rad, above.
  const Instance rounding = make_instance({{0.2, 0.5}, {0.5, 0.5 + 1e-6}, {0.8, 0.5}});
  EXPECT_EQ(segment_ids(rounding).size(), 1u);
  const Instance offset = make_instance({{0.2, 0.5}, {0.5, 0.5 + 1e-4}, {0.8, 0.5}});
  EXPECT_TRUE(segment_ids(offset).empty());
  // An off-line point next to a real segment is left out of it.
  const Instance mixed = make_instance({{0.2, 0.5}, {0.4, 0.5}, {0.6, 0.5}, {0.5, 0.5 + 1e-3}});
  ASSERT_EQ(segment_ids(mixed).size(), 1u);
  EXPECT_EQ(segment_ids(mixed)[0], (std::vector<int>{1, 2, 3}));
}

TEST(FindSegments, PositiveToleranceAcceptsQuasiStraightSets) {
  // The middle point turns the path by 2 atan(0.02 / 0.5) = 4.58 deg.
  const Instance in = make_instance({{0.2, 0.5}, {0.7, 0.52}, {1.2, 0.5}});
  EXPECT_TRUE(segment_ids(in, 0.0).empty());
  EXPECT_TRUE(segment_ids(in, 4.5).empty());
  ASSERT_EQ(segment_ids(in, 4.7).size(), 1u);
  EXPECT_EQ(segment_ids(in, 4.7)[0], (std::vector<int>{1, 2, 3}));
}

TEST(FindSegments, KeepsMaximalSetsOnlyAndCrossingLines) {
  // A row of 5 (ids 1-5) and a column of 3 through its middle point (ids 3, 6, 7): the
  // inner pairs of the row find subsets of it, which must not be reported.
  const Instance in =
      make_instance({{0.2, 0.5}, {0.4, 0.5}, {0.6, 0.5}, {0.8, 0.5}, {1.0, 0.5}, {0.6, 0.7}, {0.6, 0.9}});
  const auto segments = segment_ids(in);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_EQ(segments[0], (std::vector<int>{1, 2, 3, 4, 5}));  // larger first
  EXPECT_EQ(segments[1], (std::vector<int>{3, 6, 7}));
}

TEST(FindSegments, NoneWithoutThreeCollinearPoints) {
  EXPECT_TRUE(segment_ids(make_instance({{0.5, 0.5}})).empty());
  EXPECT_TRUE(segment_ids(make_instance({{0.5, 0.5}, {0.9, 0.6}})).empty());
  EXPECT_TRUE(segment_ids(make_instance({{0.5, 0.5}, {0.9, 0.6}, {0.7, 1.0}, {0.4, 0.9}})).empty());
}

TEST(FindSegments, RejectsBadTolerance) {
  const Instance in = make_instance({{0.5, 0.5}});
  EXPECT_THROW(find_segments(in, -1.0), InputError);
  EXPECT_THROW(find_segments(in, 90.0), InputError);
  EXPECT_THROW(find_segments(in, std::numeric_limits<double>::quiet_NaN()), InputError);
}

TEST(FindSegments, PaperLinTestbedFindsItsThreeLines) {
  // LIN: three lines of six, p1..p6, p7..p12, p13..p18 (checked by hand: consecutive
  // points turn by at most 1.4e-5 rad; the closest accidental triple, p3 p8 p13, turns by
  // 4.1e-3 rad and is not a segment). The 12-waypoint instances hold the first two.
  const std::vector<int> a = {1, 2, 3, 4, 5, 6}, b = {7, 8, 9, 10, 11, 12}, c = {13, 14, 15, 16, 17, 18};
  for (const char* name : {"LIN-12A", "LIN-12B"})
    EXPECT_EQ(segment_ids(paper_instance(name)), (std::vector<std::vector<int>>{a, b})) << name;
  for (const char* name : {"LIN-18A", "LIN-18B", "LIN-18C"})
    EXPECT_EQ(segment_ids(paper_instance(name)), (std::vector<std::vector<int>>{a, b, c})) << name;
}

TEST(FindSegments, PaperLatTestbedFindsRowsColumnsAndDiagonals) {
  // LAT is a 3 x 6 lattice, p(6r + c + 1) = O + r A + c B with row step
  // B = (0.0707, -0.0707) and column step A = (0.0707, 0.0707) (r = 0..2, c = 0..5).
  // Lines with >= 3 points: 3 rows of 6, 6 columns of 3 (direction A), 4 + 4 diagonals
  // of 3 (A + B horizontal, A - B vertical), 2 + 2 of slope A + 2B and A - 2B: 21.
  // LAT-12 holds rows 0 and 1 only, where no line but the two rows has 3 points.
  const Instance lat12 = paper_instance("LAT-12");
  EXPECT_EQ(segment_ids(lat12), (std::vector<std::vector<int>>{{1, 2, 3, 4, 5, 6}, {7, 8, 9, 10, 11, 12}}));

  const std::set<std::vector<int>> expected = {
      {1, 2, 3, 4, 5, 6}, {7, 8, 9, 10, 11, 12}, {13, 14, 15, 16, 17, 18},                   // rows
      {1, 7, 13}, {2, 8, 14}, {3, 9, 15}, {4, 10, 16}, {5, 11, 17}, {6, 12, 18},           // columns
      {1, 8, 15}, {2, 9, 16}, {3, 10, 17}, {4, 11, 18},                                   // horizontal
      {3, 8, 13}, {4, 9, 14}, {5, 10, 15}, {6, 11, 16},                                   // vertical
      {1, 9, 17}, {2, 10, 18}, {5, 9, 13}, {6, 10, 14}};                                  // A +- 2B
  // p13 is printed with one digit less than the others; the slack still puts it on
  // {1, 7, 13}, {3, 8, 13}, {5, 9, 13} and its row.
  const auto found = segment_ids(paper_instance("LAT-18"));
  EXPECT_EQ(found.size(), 21u);
  EXPECT_EQ(as_sorted_sets(found), expected);
  EXPECT_EQ(found[0], (std::vector<int>{1, 2, 3, 4, 5, 6}));  // larger first, each along its line
  EXPECT_EQ(found[2], (std::vector<int>{13, 14, 15, 16, 17, 18}));
}

// ---------------------------------------------------------------- steps 2-5

TEST(CandidateOptions, ValidateNamesTheOption) {
  auto message = [](auto change) {
    CandidateOptions o;
    change(o);
    try {
      o.validate();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NO_THROW(CandidateOptions().validate());
  EXPECT_NE(message([](CandidateOptions& o) { o.alpha = 0.0; }).find("alpha"), std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.alpha = 1.5; }).find("1.5"), std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.beta = std::nan(""); }).find("beta"), std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.segment_rounds = 0; }).find("segment-rounds"), std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.join_rounds = 100001; }).find("join-rounds"), std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.segment_rounds = o.join_rounds = 100000; }).find("*"),
            std::string::npos);
  EXPECT_NE(message([](CandidateOptions& o) { o.angle_tolerance_deg = 90; }).find("angle-tol"), std::string::npos);
  CandidateOptions alpha_one;
  alpha_one.alpha = alpha_one.beta = 1.0;
  EXPECT_NO_THROW(alpha_one.validate());
}

TEST(CandidateOrders, EveryOrderIsAPermutationAndTheListIsSorted) {
  for (const char* name : kPaperInstances)
    for (bool sub_segments : {false, true}) {
      const Instance in = paper_instance(name);
      CandidateOptions o;
      o.include_sub_segments = sub_segments;
      CandidateSummary summary;
      const auto candidates = generate_candidate_orders(in, o, &summary);
      ASSERT_FALSE(candidates.empty());
      EXPECT_EQ(summary.orders_generated, o.segment_rounds * o.join_rounds);
      EXPECT_EQ(summary.distinct_orders, static_cast<int>(candidates.size()));
      EXPECT_EQ(summary.segments_found, static_cast<int>(find_segments(in, 0.0).size()));
      std::set<std::vector<int>> distinct;
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        EXPECT_TRUE(is_permutation_of_ids(in, candidates[k].order)) << name;
        EXPECT_DOUBLE_EQ(candidates[k].turning_angle, total_turning_angle(in, candidates[k].order));
        // Totals within the 1e-9 rad grid of step 5 count as ties, broken by the ids.
        if (k > 0) {
          EXPECT_LE(candidates[k - 1].turning_angle, candidates[k].turning_angle + 1e-9);
          if (std::abs(candidates[k - 1].turning_angle - candidates[k].turning_angle) < 1e-12) {
            EXPECT_LT(candidates[k - 1].order, candidates[k].order);
          }
        }
        distinct.insert(candidates[k].order);
      }
      EXPECT_EQ(distinct.size(), candidates.size()) << name;
    }
}

TEST(CandidateOrders, ChosenSegmentsAreTraversedWhole) {
  // On LIN the three lines are disjoint, so with whole lines only step 2 always chooses
  // all of them whole. (With sub-segments a chosen run is whole, a line need not be.)
  CandidateOptions whole_lines;
  whole_lines.include_sub_segments = false;
  const Instance lin = paper_instance("LIN-18A");
  for (const auto& c : generate_candidate_orders(lin, whole_lines))
    for (const Segment& s : find_segments(lin, 0.0)) {
      std::vector<int> ids;
      for (int m : s.members) ids.push_back(lin.waypoints[m].id);
      EXPECT_TRUE(contiguous(c.order, ids));
    }

  // A single segment (ids 1-4 on y = 0.5) among scattered points.
  const Instance in = make_instance({{0.2, 0.5}, {0.4, 0.5}, {0.6, 0.5}, {0.8, 0.5}, {0.3, 1.0}, {0.75, 0.9},
                                     {0.55, 0.1}, {1.1, 0.25}},
                                    {1.2, 0.6}, {0.1, 1.1});
  ASSERT_EQ(segment_ids(in).size(), 1u);
  CandidateOptions o = whole_lines;
  o.segment_rounds = 5;
  o.join_rounds = 200;
  const auto candidates = generate_candidate_orders(in, o);
  EXPECT_GT(candidates.size(), 10u);
  for (const auto& c : candidates) EXPECT_TRUE(contiguous(c.order, {1, 2, 3, 4}));
}

TEST(CandidateOrders, SameSeedSameListOtherSeedsDiffer) {
  const Instance in = paper_instance("LAT-18");
  CandidateOptions o;
  const auto first = generate_candidate_orders(in, o);
  const auto again = generate_candidate_orders(in, o);
  ASSERT_EQ(first.size(), again.size());
  for (std::size_t k = 0; k < first.size(); ++k) EXPECT_EQ(first[k].order, again[k].order);

  int differing = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    o.seed = seed;
    const auto other = generate_candidate_orders(in, o);
    bool same = other.size() == first.size();
    for (std::size_t k = 0; same && k < first.size(); ++k) same = other[k].order == first[k].order;
    differing += same ? 0 : 1;
  }
  EXPECT_EQ(differing, 3);
}

TEST(CandidateOrders, EdgeCases) {
  // One waypoint: the only order.
  const auto one = generate_candidate_orders(make_instance({{0.7, 0.7}}), CandidateOptions());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].order, std::vector<int>{1});

  // No segment: every waypoint is isolated; still permutations.
  const Instance scattered = make_instance({{0.5, 0.5}, {0.9, 0.6}, {0.7, 1.0}, {0.4, 0.9}});
  CandidateSummary summary;
  const auto loose = generate_candidate_orders(scattered, CandidateOptions(), &summary);
  EXPECT_EQ(summary.segments_found, 0);
  EXPECT_GT(loose.size(), 1u);
  for (const auto& c : loose) EXPECT_TRUE(is_permutation_of_ids(scattered, c.order));

  // All on one line, whole lines only: it is traversed whole, one way or the other.
  const Instance line = make_instance({{0.4, 0.2}, {0.6, 0.4}, {0.8, 0.6}, {1.0, 0.8}}, {1.5, 0.5}, {0.2, 0.6});
  CandidateOptions whole_lines;
  whole_lines.include_sub_segments = false;
  const auto along = generate_candidate_orders(line, whole_lines);
  std::set<std::vector<int>> orders;
  for (const auto& c : along) orders.insert(c.order);
  EXPECT_TRUE(orders.size() >= 1 && orders.size() <= 2);
  for (const auto& o : orders)
    EXPECT_TRUE(o == (std::vector<int>{1, 2, 3, 4}) || o == (std::vector<int>{4, 3, 2, 1}));

  // Two waypoints, alpha = beta = 1: fully greedy, a single order.
  CandidateOptions greedy;
  greedy.alpha = greedy.beta = 1.0;
  EXPECT_EQ(generate_candidate_orders(make_instance({{0.5, 0.5}, {0.9, 0.6}}), greedy).size(), 1u);
}

// ---------------------------------------------------------------- the paper's orders

TEST(PaperOrders, Lin12aMultiStartOrderIsTheTopCandidate) {
  const Instance in = paper_instance("LIN-12A");
  const auto candidates = generate_candidate_orders(in, CandidateOptions());
  EXPECT_EQ(rank_of(candidates, in.reference_orders.at("paper-multistart")), 1);
}

TEST(PaperOrders, Lat12NeedsSubSegments) {
  // The paper's LAT-12 order 1 8 9 10 11 12 6 5 4 3 2 7 splits both rows (1 | 8..12 |
  // 6..2 | 7). With maximal segments the two rows of LAT-12 are its only segments, they
  // are disjoint, so every selection takes both whole: the order cannot be generated.
  const Instance in = paper_instance("LAT-12");
  const std::vector<int>& paper = in.reference_orders.at("paper-multistart");
  CandidateOptions whole_lines;
  whole_lines.include_sub_segments = false;
  const auto maximal_only = generate_candidate_orders(in, whole_lines);
  EXPECT_EQ(rank_of(maximal_only, paper), 0);
  for (const auto& c : maximal_only) {
    EXPECT_TRUE(contiguous(c.order, {1, 2, 3, 4, 5, 6}));
    EXPECT_TRUE(contiguous(c.order, {7, 8, 9, 10, 11, 12}));
  }

  // With the paper's literal step 1 (every run of >= 3 of a line is a segment) it is
  // generated with the default rounds and seed.
  CandidateOptions o;
  o.include_sub_segments = true;
  EXPECT_GT(rank_of(generate_candidate_orders(in, o), paper), 0);
}

TEST(PaperOrders, OrdersThatNeedSubSegmentsAreGeneratedWithThem) {
  // LIN-12B's paper order 12 11 | 1..6 | 10..7 splits line p7..p12 and so needs them too.
  const Instance in = paper_instance("LIN-12B");
  const std::vector<int>& paper = in.reference_orders.at("paper-multistart");
  CandidateOptions whole_lines;
  whole_lines.include_sub_segments = false;
  EXPECT_EQ(rank_of(generate_candidate_orders(in, whole_lines), paper), 0);
  CandidateOptions o;
  o.include_sub_segments = true;
  EXPECT_GT(rank_of(generate_candidate_orders(in, o), paper), 0);
}

}  // namespace
}  // namespace multigoal
