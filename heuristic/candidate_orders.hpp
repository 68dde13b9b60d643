#pragma once
// Steps 1-5 of the paper's multi-start (its section 3.1, Figure 3): promising visit
// orders from the geometry alone, before any trajectory optimisation.
//
// 1. segments: maximal sets of >= 3 waypoints on one line (angle tolerance);
// 2. biased selection of segments, most waypoints first (parameter alpha);
// 3. biased joins of segment ends, isolated waypoints, start and goal, shortest first
//    (parameter beta), into one simple path start -> every waypoint once -> goal, each
//    chosen segment traversed whole in one direction;
// 4. rounds of 2 and, for each, rounds of 3; distinct orders kept;
// 5. orders ranked by total turning angle, smallest first.

#include <cstdint>
#include <vector>

#include "base/option_table.hpp"
#include "model/instance.hpp"

namespace multigoal {

// A reproducible source of U(0, 1) draws, the same on every platform for a given seed.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // in (0, 1), never 0 or 1
 private:
  std::uint64_t state_;
};

// docs/formulation.md, section 5: position floor(ln U / ln(1 - beta)) mod n of a list of n
// items sorted best first; position k has probability close to beta (1 - beta)^k.
int biased_position(double beta, int n, SplitMix64& rng);
// The same in two steps, for a caller that can stop listing once it knows the answer:
// the draw (one uniform, none for beta = 1), then the position in a list of n. Whenever
// more than `draw.rank` items are listed, the position is draw.rank itself.
struct BiasedDraw {
  double rank = 0.0;  // before folding into [0, n); may be infinite for a tiny beta
  double uniform = 0.0;
};
BiasedDraw biased_draw(double beta, SplitMix64& rng);
int biased_position(const BiasedDraw& draw, int n);

// A set of waypoints on one line, as indices into Instance::waypoints, sorted along it.
struct Segment {
  std::vector<int> members;
};

// Every maximal set of >= 3 waypoints such that each is within angle_tolerance_deg of
// the line through the set (0 = exactly collinear up to a documented numerical slack).
std::vector<Segment> find_segments(const Instance& instance, double angle_tolerance_deg);

// Sum over interior points of start -> order -> goal of the turning angle (0 straight
// on, pi for a reversal). `order` holds waypoint ids.
double total_turning_angle(const Instance& instance, const std::vector<int>& order);

struct CandidateOptions {
  double alpha = 0.25;          // step 2 bias
  double beta = 0.25;           // step 3 bias
  // The paper used 10-15 rounds of step 2 and 30 of step 3. Generation costs
  // milliseconds and the NLP count stays nlp_top, so the defaults search more: with
  // 15 x 30 the default seed's LIN-18B best was 4.2566, with 50 x 60 it is 4.0241 on
  // every seed tried (docs/heuristic.md, Multi-start heuristic).
  int segment_rounds = 50;      // step 4: rounds of step 2
  int join_rounds = 60;         // step 4: rounds of step 3 per round of step 2
  double angle_tolerance_deg = 0.0;
  // Step 2 also offers every run of >= 3 consecutive members of a segment, as the paper's
  // step 1 literally does (each pair with >= 2 collinear waypoints between them is a
  // segment). Without it a line is always chosen whole or not at all, which rules out
  // the paper's own orders on LIN-12B, LIN-18B, LAT-12 and LAT-18.
  bool include_sub_segments = true;
  std::uint64_t seed = 20261214;

  void validate() const;  // throws InputError naming the option
};
const OptionTable<CandidateOptions>& candidate_option_table();

struct CandidateOrder {
  std::vector<int> order;   // waypoint ids
  double turning_angle;     // total, radians
};

struct CandidateSummary {
  int segments_found = 0;
  int orders_generated = 0;  // segment_rounds * join_rounds
  int distinct_orders = 0;
};

// Distinct orders sorted by turning angle ascending (ties, within 1e-9 rad: lexicographic
// order of ids),
// so that the same seed and options give the same list.
std::vector<CandidateOrder> generate_candidate_orders(const Instance& instance, const CandidateOptions& options,
                                                      CandidateSummary* summary = nullptr);

}  // namespace multigoal
