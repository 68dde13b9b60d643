#include "heuristic/order_moves.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "model/instance.hpp"  // InputError

namespace multigoal {

const char* to_string(MoveKind kind) {
  switch (kind) {
    case MoveKind::Reversal: return "2-opt";
    case MoveKind::RunMove: return "or-opt";
    case MoveKind::Swap: return "swap";
    case MoveKind::DoubleBridge: return "double-bridge";
  }
  return "unknown";
}

std::string OrderMove::describe() const {
  const std::string kind_name = to_string(kind);
  switch (kind) {
    case MoveKind::Reversal: return kind_name + " " + std::to_string(a) + ".." + std::to_string(b);
    case MoveKind::RunMove:
      return kind_name + " " + std::to_string(a) + ".." + std::to_string(b) + " to " + std::to_string(c) +
             (reversed ? " reversed" : "");
    case MoveKind::Swap: return kind_name + " " + std::to_string(a) + " " + std::to_string(b);
    case MoveKind::DoubleBridge:
      return kind_name + " " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c);
  }
  return kind_name;
}

nlohmann::json OrderMove::to_json() const {
  nlohmann::json j = {{"kind", to_string(kind)}, {"a", a}, {"b", b}, {"description", describe()}};
  if (kind == MoveKind::RunMove || kind == MoveKind::DoubleBridge) j["c"] = c;
  if (kind == MoveKind::RunMove) j["reversed"] = reversed;
  return j;
}

std::vector<int> apply_move(const std::vector<int>& order, const OrderMove& m) {
  const int n = static_cast<int>(order.size());
  auto fail = [&]() {
    throw std::invalid_argument("apply_move: " + m.describe() + " does not fit an order of " + std::to_string(n));
  };
  std::vector<int> out = order;
  switch (m.kind) {
    case MoveKind::Reversal:
      if (!(0 <= m.a && m.a < m.b && m.b < n)) fail();
      std::reverse(out.begin() + m.a, out.begin() + m.b + 1);
      break;
    case MoveKind::Swap:
      if (!(0 <= m.a && m.a < m.b && m.b < n)) fail();
      std::swap(out[m.a], out[m.b]);
      break;
    case MoveKind::RunMove: {
      if (!(0 <= m.a && m.a <= m.b && m.b < n)) fail();
      std::vector<int> run(order.begin() + m.a, order.begin() + m.b + 1);
      if (m.reversed) std::reverse(run.begin(), run.end());
      std::vector<int> rest(order.begin(), order.begin() + m.a);
      rest.insert(rest.end(), order.begin() + m.b + 1, order.end());
      if (!(0 <= m.c && m.c <= static_cast<int>(rest.size()) && m.c != m.a)) fail();
      out = rest;
      out.insert(out.begin() + m.c, run.begin(), run.end());
      break;
    }
    case MoveKind::DoubleBridge:
      if (!(0 <= m.a && m.a < m.b && m.b < m.c && m.c <= n)) fail();
      out.assign(order.begin(), order.begin() + m.a);
      out.insert(out.end(), order.begin() + m.b, order.begin() + m.c);
      out.insert(out.end(), order.begin() + m.a, order.begin() + m.b);
      out.insert(out.end(), order.begin() + m.c, order.end());
      break;
  }
  return out;
}

namespace {
// The names of the move kinds on the command line and in results, with their switches.
struct MoveKindName {
  const char* name;
  bool NeighbourhoodOptions::*enabled;
};
constexpr MoveKindName kMoveKindNames[] = {{"2opt", &NeighbourhoodOptions::reversals},
                                           {"oropt", &NeighbourhoodOptions::run_moves},
                                           {"swap", &NeighbourhoodOptions::swaps}};

std::string neighbourhoods_text(const NeighbourhoodOptions& o) {
  std::string text;
  for (const auto& kind : kMoveKindNames)
    if (o.*kind.enabled) text += (text.empty() ? "" : ",") + std::string(kind.name);
  return text;
}

void set_neighbourhoods(NeighbourhoodOptions& o, const std::string& text) {
  for (const auto& kind : kMoveKindNames) o.*kind.enabled = false;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    bool known = false;
    for (const auto& kind : kMoveKindNames)
      if (item == kind.name) known = o.*kind.enabled = true;
    if (!known)
      throw InputError("neighbourhoods (--ls-neighbourhoods): '" + item + "' is not one of 2opt, oropt, swap");
    begin = end + 1;
  }
}
}  // namespace

const OptionTable<NeighbourhoodOptions>& neighbourhood_option_table() {
  using namespace option_range;
  static const OptionTable<NeighbourhoodOptions> table =
      OptionTable<NeighbourhoodOptions>()
          .custom("neighbourhoods", "--ls-neighbourhoods", neighbourhoods_text, set_neighbourhoods,
                  "Moves, comma-separated: 2opt, oropt, swap")
          .number("max_run", "--ls-max-run", &NeighbourhoodOptions::max_run, closed(1, 3),
                  "Longest run an or-opt move carries");
  return table;
}

void NeighbourhoodOptions::validate() const {
  if (!reversals && !run_moves && !swaps)
    throw InputError("neighbourhoods (--ls-neighbourhoods): at least one of 2opt, oropt, swap must be enabled");
  neighbourhood_option_table().validate(*this);
}

std::vector<OrderMove> enumerate_moves(int n, const NeighbourhoodOptions& options) {
  std::vector<OrderMove> moves;
  if (options.reversals)
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) moves.push_back({MoveKind::Reversal, a, b, 0, false});
  if (options.run_moves)
    for (int length = 1; length <= options.max_run && length < n; ++length)
      for (int a = 0; a + length <= n; ++a)
        for (int c = 0; c <= n - length; ++c) {
          if (c == a) continue;  // back where it was
          moves.push_back({MoveKind::RunMove, a, a + length - 1, c, false});
          // A single waypoint has no direction.
          if (length > 1) moves.push_back({MoveKind::RunMove, a, a + length - 1, c, true});
        }
  if (options.swaps)
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) moves.push_back({MoveKind::Swap, a, b, 0, false});
  return moves;
}

OrderMove random_double_bridge(int n, SplitMix64& rng) {
  if (n < 3) throw std::invalid_argument("random_double_bridge: needs at least 3 visits");
  // Three distinct cut points in 0..n, drawn until distinct: Q and R are never empty,
  // P and T may be.
  auto draw = [&rng](int lo, int hi) {  // uniform in [lo, hi]
    return lo + std::min(hi - lo, static_cast<int>(rng.uniform() * (hi - lo + 1)));
  };
  int cuts[3];
  for (;;) {
    for (int& x : cuts) x = draw(0, n);
    std::sort(cuts, cuts + 3);
    if (cuts[0] < cuts[1] && cuts[1] < cuts[2]) break;
  }
  return {MoveKind::DoubleBridge, cuts[0], cuts[1], cuts[2], false};
}

}  // namespace multigoal
