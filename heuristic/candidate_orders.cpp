#include "heuristic/candidate_orders.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "base/number_format.hpp"

// Conventions fixed here (the paper leaves them open):
//
// Step 1, membership. A pair (i, j) of waypoints is taken as the two ends of a
// candidate segment; waypoint k joins it when the path i -> k -> j turns at k by at most
// the tolerance, i.e. the interior angle at k is at least 180 deg - tolerance (the
// paper's test, docs/formulation.md, section 5). Because the tolerance is below 90 deg, such a
// k always projects strictly between i and j, so i and j are the set's ends and the set
// found from the pair of its two ends contains every member; sets found from inner pairs
// are subsets and are dropped. With a tolerance > 0 the members lie in a thin lens around
// the chord i-j; two members close to each other on opposite sides of the chord can make
// the polyline through the members zig-zag more than the tolerance. That is accepted:
// the test stays the paper's, and step 5 penalises zig-zags anyway.
//
// Numerical slack for "exactly collinear". kCollinearSlack_rad is added to the
// tolerance. The paper's coordinates have 6 significant digits, so each point is off its
// ideal line by up to ~1e-6 m; seen from members only ~0.05 m apart that is a turn of up
// to ~4e-5 rad. Measured on the seven instances: true members turn by at most 1.43e-5
// rad (LIN p4-p5-p6), the nearest spurious triple turns by 4.13e-3 rad (LIN p3-p8-p13),
// the nearest one on LAT by 0.142 rad. 1e-4 rad (0.0057 deg) sits a factor 7 above the
// former and 40 below the latter; it also absorbs LAT p13, printed with one digit less.
// A turning angle at k is used rather than the angle seen from i because it never
// extrapolates: k always lies between the two points it is measured against.
//
// Step 3 treats the start and the goal as pieces like any other, so they take part in
// the shortest-first order: on the paper's instances, where they lie away from the
// waypoints, they are usually joined last.

namespace multigoal {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCollinearSlack_rad = 1e-4;
constexpr double kTurningAngleGrid_rad = 1e-9;
constexpr int kMaxRounds = 100000;
constexpr long long kMaxOrdersGenerated = 10000000;  // keeps memory and the int counters sane

// Angle between (b - a) and (c - b), in [0, pi]; atan2 keeps it accurate near 0 and pi.
double turning_angle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double ux = b[0] - a[0], uy = b[1] - a[1];
  const double vx = c[0] - b[0], vy = c[1] - b[1];
  return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy);
}

void check_angle_tolerance(double angle_tolerance_deg) {
  if (!(angle_tolerance_deg >= 0.0 && angle_tolerance_deg < 90.0))
    throw InputError("angle-tol must be in [0, 90) degrees, got " + format_number(angle_tolerance_deg, 10));
}

std::vector<int> sorted_copy(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// Step 2 sort key: most members first; equal sizes by their (sorted) waypoint ids, so
// the order never depends on how the list was built.
struct SegmentRank {
  std::size_t size;
  std::vector<int> ids;
  bool operator<(const SegmentRank& other) const {
    if (size != other.size) return size > other.size;
    return ids < other.ids;
  }
};

SegmentRank rank_of(const Instance& instance, const std::vector<int>& members) {
  std::vector<int> ids;
  for (int m : members) ids.push_back(instance.waypoints[m].id);
  return {members.size(), sorted_copy(ids)};
}

void sort_for_selection(const Instance& instance, std::vector<std::vector<int>>& list) {
  std::sort(list.begin(), list.end(), [&](const std::vector<int>& a, const std::vector<int>& b) {
    return rank_of(instance, a) < rank_of(instance, b);
  });
}

// Every run of >= 3 consecutive members of each segment (the segment itself included),
// without repeats.
std::vector<std::vector<int>> with_sub_segments(const std::vector<Segment>& segments) {
  std::vector<std::vector<int>> runs;
  std::set<std::vector<int>> seen;
  for (const Segment& s : segments) {
    const int m = static_cast<int>(s.members.size());
    for (int first = 0; first < m; ++first)
      for (int last = first + 2; last < m; ++last) {
        std::vector<int> run(s.members.begin() + first, s.members.begin() + last + 1);
        if (seen.insert(sorted_copy(run)).second) runs.push_back(run);
      }
  }
  return runs;
}

// Step 2: a biased sequence of disjoint segments, most members first. Each element of
// `segments` is a list of waypoint indices ordered along its line.
std::vector<std::vector<int>> select_segments(const Instance& instance, std::vector<std::vector<int>> list,
                                              double alpha, SplitMix64& rng) {
  std::vector<std::vector<int>> chosen;
  sort_for_selection(instance, list);
  while (!list.empty()) {
    const int pick = biased_position(alpha, static_cast<int>(list.size()), rng);
    std::vector<int> taken = list[pick];
    list.erase(list.begin() + pick);
    const std::vector<int> taken_sorted = sorted_copy(taken);

    // What is left of a segment still lies on its line, in the same order along it.
    std::vector<std::vector<int>> remaining;
    std::set<std::vector<int>> seen;
    for (std::vector<int>& s : list) {
      s.erase(std::remove_if(s.begin(), s.end(),
                             [&](int m) { return std::binary_search(taken_sorted.begin(), taken_sorted.end(), m); }),
              s.end());
      // Two segments can be left with the same members; one copy is enough.
      if (s.size() >= 3 && seen.insert(sorted_copy(s)).second) remaining.push_back(std::move(s));
    }
    list = std::move(remaining);
    sort_for_selection(instance, list);
    chosen.push_back(std::move(taken));
  }
  return chosen;
}

// Step 3 on one selection of segments. Nodes: 0 is the start, 1 the goal, 2 + i
// waypoint i. The list of candidate connections is computed once per selection (the
// paper's distanceList) and filtered for feasibility before every draw.
class PathJoiner {
 public:
  PathJoiner(const Instance& instance, const std::vector<std::vector<int>>& chosen)
      : instance_(instance), node_count_(2 + static_cast<int>(instance.waypoints.size())) {
    piece_of_.assign(node_count_, -1);
    initial_capacity_.assign(node_count_, 0);
    // The start and the goal each take one connection; they are pieces 0 and 1.
    piece_of_[kStart] = 0;
    piece_of_[kGoal] = 1;
    initial_capacity_[kStart] = initial_capacity_[kGoal] = 1;
    int piece_count = 2;
    for (const std::vector<int>& s : chosen) {
      for (std::size_t k = 0; k < s.size(); ++k) {
        piece_of_[node_of(s[k])] = piece_count;
        if (k > 0) internal_links_.emplace_back(node_of(s[k - 1]), node_of(s[k]));
      }
      initial_capacity_[node_of(s.front())] = 1;
      initial_capacity_[node_of(s.back())] = 1;
      ++piece_count;
    }
    for (int node = 2; node < node_count_; ++node)
      if (piece_of_[node] < 0) {  // an isolated waypoint: one connection on each side
        piece_of_[node] = piece_count++;
        initial_capacity_[node] = 2;
      }
    piece_count_ = piece_count;

    std::vector<int> connectable;
    for (int node = 0; node < node_count_; ++node)
      if (initial_capacity_[node] > 0) connectable.push_back(node);
    for (std::size_t a = 0; a < connectable.size(); ++a)
      for (std::size_t b = a + 1; b < connectable.size(); ++b)
        if (piece_of_[connectable[a]] != piece_of_[connectable[b]])
          connections_.push_back({distance(position(connectable[a]), position(connectable[b])), connectable[a],
                                  connectable[b]});
    // Shortest first; equal lengths by node numbers (a < b within each connection).
    std::sort(connections_.begin(), connections_.end(), [](const Connection& x, const Connection& y) {
      if (x.length != y.length) return x.length < y.length;
      if (x.a != y.a) return x.a < y.a;
      return x.b < y.b;
    });
  }

  // One biased join; returns the waypoint ids from start to goal.
  //
  // It cannot get stuck. Every chain is a simple path whose free connections sit at its
  // ends: one for the chain holding the start and one for the chain holding the goal
  // (their other end is the start or goal itself, or already used), two for any other
  // chain (an isolated waypoint counts as both ends). Every pair of connectable points
  // of different pieces is in the list. With >= 3 chains there is a chain holding neither
  // start nor goal, and joining one of its ends to the free end of the start's chain is
  // feasible; with 2 chains, the free ends of the start's and the goal's chains are. Each
  // join merges two chains, so after piece_count - 1 joins one chain start..goal holds
  // every waypoint, and no join ever closes a cycle.
  std::vector<int> join(double beta, SplitMix64& rng) const {
    std::vector<int> capacity = initial_capacity_;
    std::vector<int> chain_of = piece_of_;
    std::vector<std::vector<int>> neighbours(node_count_);
    for (const auto& [u, v] : internal_links_) {
      neighbours[u].push_back(v);
      neighbours[v].push_back(u);
    }

    std::vector<const Connection*> feasible;
    for (int chains_left = piece_count_; chains_left > 1; --chains_left) {
      // The list is needed only up to the drawn rank (usually a few entries, where a
      // full scan of the O(N^2) connections for each of the N joins made step 3 cost
      // O(N^3) per order: 25 s of the multi-start at 200 waypoints).
      const BiasedDraw draw = biased_draw(beta, rng);
      feasible.clear();
      const int start_chain = chain_of[kStart], goal_chain = chain_of[kGoal];
      for (const Connection& c : connections_) {
        if (capacity[c.a] == 0 || capacity[c.b] == 0) continue;
        const int ca = chain_of[c.a], cb = chain_of[c.b];
        if (ca == cb) continue;
        const bool closes_path = (ca == start_chain && cb == goal_chain) || (ca == goal_chain && cb == start_chain);
        if (closes_path && chains_left > 2) continue;
        feasible.push_back(&c);
        if (static_cast<double>(feasible.size()) > draw.rank) break;
      }
      if (feasible.empty()) throw std::logic_error("candidate orders: no feasible join left (cannot happen)");
      const Connection& c = *feasible[biased_position(draw, static_cast<int>(feasible.size()))];
      --capacity[c.a];
      --capacity[c.b];
      neighbours[c.a].push_back(c.b);
      neighbours[c.b].push_back(c.a);
      const int absorbed = chain_of[c.b], kept = chain_of[c.a];
      for (int& label : chain_of)
        if (label == absorbed) label = kept;
    }

    std::vector<int> order;
    int previous = -1, current = kStart;
    while (current != kGoal) {
      const std::vector<int>& next = neighbours[current];
      const int step = (next.size() == 1 || next[0] != previous) ? next[0] : next[1];
      previous = current;
      current = step;
      if (current != kGoal) order.push_back(instance_.waypoints[current - 2].id);
    }
    if (order.size() != instance_.waypoints.size())
      throw std::logic_error("candidate orders: joined path misses waypoints (cannot happen)");
    return order;
  }

 private:
  static constexpr int kStart = 0;
  static constexpr int kGoal = 1;
  struct Connection {
    double length;
    int a, b;
  };

  static int node_of(int waypoint_index) { return waypoint_index + 2; }
  const Vec2& position(int node) const {
    if (node == kStart) return instance_.start;
    if (node == kGoal) return instance_.goal;
    return instance_.waypoints[node - 2].p;
  }

  const Instance& instance_;
  int node_count_;
  int piece_count_ = 0;
  std::vector<int> piece_of_;
  std::vector<int> initial_capacity_;
  std::vector<std::pair<int, int>> internal_links_;  // consecutive members of a chosen segment
  std::vector<Connection> connections_;
};

}  // namespace

std::uint64_t SplitMix64::next() {
  state_ += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() {
  const double u = (static_cast<double>(next() >> 11) + 0.5) * 0x1p-53;
  // Above 1/2 the half step is below the spacing of doubles and rounds to even; for the
  // largest draw that gives exactly 1, which would make ln U = 0.
  return u < 1.0 ? u : std::nextafter(1.0, 0.0);
}

BiasedDraw biased_draw(double beta, SplitMix64& rng) {
  if (!(beta > 0.0 && beta <= 1.0)) throw std::invalid_argument("biased_position: beta must be in (0, 1]");
  if (beta == 1.0) return {};
  BiasedDraw draw;
  draw.uniform = rng.uniform();
  draw.rank = std::floor(std::log(draw.uniform) / std::log1p(-beta));
  return draw;
}

int biased_position(const BiasedDraw& draw, int n) {
  if (n < 1) throw std::invalid_argument("biased_position: n must be >= 1");
  // Only a beta below ~1e-307 overflows the quotient; its law is uniform over n anyway.
  if (!std::isfinite(draw.rank)) return static_cast<int>(std::floor(draw.uniform * n)) % n;
  return static_cast<int>(std::fmod(draw.rank, static_cast<double>(n)));
}

int biased_position(double beta, int n, SplitMix64& rng) {
  if (n < 1) throw std::invalid_argument("biased_position: n must be >= 1");
  return biased_position(biased_draw(beta, rng), n);
}

std::vector<Segment> find_segments(const Instance& instance, double angle_tolerance_deg) {
  check_angle_tolerance(angle_tolerance_deg);
  const double limit = angle_tolerance_deg * kPi / 180.0 + kCollinearSlack_rad;
  const std::vector<Waypoint>& w = instance.waypoints;
  const int n = static_cast<int>(w.size());

  // Sets found from every pair, as index lists ordered along the chord from i to j.
  std::vector<std::vector<int>> found;
  std::set<std::vector<int>> seen;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      std::vector<int> members = {i, j};
      for (int k = 0; k < n; ++k)
        if (k != i && k != j && turning_angle(w[i].p, w[k].p, w[j].p) <= limit) members.push_back(k);
      if (members.size() < 3) continue;
      const double dx = w[j].p[0] - w[i].p[0], dy = w[j].p[1] - w[i].p[1];
      auto along = [&](int m) { return (w[m].p[0] - w[i].p[0]) * dx + (w[m].p[1] - w[i].p[1]) * dy; };
      std::sort(members.begin(), members.end(), [&](int a, int b) {
        const double ta = along(a), tb = along(b);
        return ta != tb ? ta < tb : a < b;
      });
      if (seen.insert(sorted_copy(members)).second) found.push_back(std::move(members));
    }

  // Keep the maximal sets only.
  std::vector<std::vector<int>> sorted_sets;
  for (const std::vector<int>& s : found) sorted_sets.push_back(sorted_copy(s));
  std::vector<std::pair<std::vector<int>, Segment>> maximal;  // (sorted indices, segment)
  for (std::size_t a = 0; a < found.size(); ++a) {
    bool inside_another = false;
    for (std::size_t b = 0; b < found.size() && !inside_another; ++b)
      inside_another = b != a && sorted_sets[b].size() > sorted_sets[a].size() &&
                       std::includes(sorted_sets[b].begin(), sorted_sets[b].end(), sorted_sets[a].begin(),
                                     sorted_sets[a].end());
    if (!inside_another) maximal.push_back({sorted_sets[a], Segment{found[a]}});
  }

  // Largest first, then by the sorted member indices.
  std::sort(maximal.begin(), maximal.end(), [](const auto& x, const auto& y) {
    if (x.first.size() != y.first.size()) return x.first.size() > y.first.size();
    return x.first < y.first;
  });
  std::vector<Segment> segments;
  for (auto& entry : maximal) segments.push_back(std::move(entry.second));
  return segments;
}

double total_turning_angle(const Instance& instance, const std::vector<int>& order) {
  std::vector<Vec2> path = {instance.start};
  for (int id : order) {
    const int index = instance.index_of(id);
    if (index < 0) throw InputError("turning angle: unknown waypoint id " + std::to_string(id));
    path.push_back(instance.waypoints[index].p);
  }
  path.push_back(instance.goal);
  double total = 0.0;
  for (std::size_t k = 1; k + 1 < path.size(); ++k) total += turning_angle(path[k - 1], path[k], path[k + 1]);
  return total;
}

const OptionTable<CandidateOptions>& candidate_option_table() {
  using namespace option_range;
  using O = CandidateOptions;
  static const OptionTable<O> table = OptionTable<O>()
      .number("alpha", "--alpha", &O::alpha, open_closed(0, 1), "Bias of the segment selection (step 2)")
      .number("beta", "--beta", &O::beta, open_closed(0, 1), "Bias of the joins (step 3)")
      .number("segment_rounds", "--segment-rounds", &O::segment_rounds, closed(1, kMaxRounds), "Rounds of step 2")
      .number("join_rounds", "--join-rounds", &O::join_rounds, closed(1, kMaxRounds),
              "Rounds of step 3 per round of step 2")
      .number("angle_tolerance_deg", "--angle-tol", &O::angle_tolerance_deg, closed_open(0, 90),
              "Segment angle tolerance [deg] (0: collinear)")
      .flag("include_sub_segments", "--sub-segments,!--whole-lines", &O::include_sub_segments,
            "Step 2 may also choose runs of >= 3 consecutive points of a line (default), or only whole lines")
      .number("seed", "--seed", &O::seed, any(), "Random seed");
  return table;
}

void CandidateOptions::validate() const {
  candidate_option_table().validate(*this);
  if (static_cast<long long>(segment_rounds) * join_rounds > kMaxOrdersGenerated)
    throw InputError("segment_rounds * join_rounds (--segment-rounds, --join-rounds) must be at most " +
                     std::to_string(kMaxOrdersGenerated) + ", got " + std::to_string(segment_rounds) + " * " +
                     std::to_string(join_rounds));
}

std::vector<CandidateOrder> generate_candidate_orders(const Instance& instance, const CandidateOptions& options,
                                                      CandidateSummary* summary) {
  options.validate();
  const std::vector<Segment> segments = find_segments(instance, options.angle_tolerance_deg);
  std::vector<std::vector<int>> selection_list;
  if (options.include_sub_segments) {
    selection_list = with_sub_segments(segments);
  } else {
    for (const Segment& s : segments) selection_list.push_back(s.members);
  }

  // One stream, consumed in loop order: the draws of a step-2 round, then those of its
  // join rounds, then the next step-2 round.
  SplitMix64 rng(options.seed);
  std::set<std::vector<int>> distinct;
  for (int round = 0; round < options.segment_rounds; ++round) {
    const PathJoiner joiner(instance, select_segments(instance, selection_list, options.alpha, rng));
    for (int join_round = 0; join_round < options.join_rounds; ++join_round)
      distinct.insert(joiner.join(options.beta, rng));
  }

  // Step 5. Orders whose turns all go the same way have the same total (the net change
  // of direction), so exact ties are common and would otherwise be decided by rounding
  // noise: compare the totals on a 1e-9 rad grid, then by the ids.
  std::vector<CandidateOrder> candidates;
  for (const std::vector<int>& order : distinct) candidates.push_back({order, total_turning_angle(instance, order)});
  auto grid = [](double angle) { return std::llround(angle / kTurningAngleGrid_rad); };
  std::sort(candidates.begin(), candidates.end(), [&](const CandidateOrder& x, const CandidateOrder& y) {
    const long long gx = grid(x.turning_angle), gy = grid(y.turning_angle);
    if (gx != gy) return gx < gy;
    return x.order < y.order;
  });

  if (summary) {
    summary->segments_found = static_cast<int>(segments.size());
    summary->orders_generated = options.segment_rounds * options.join_rounds;
    summary->distinct_orders = static_cast<int>(candidates.size());
  }
  return candidates;
}

}  // namespace multigoal
