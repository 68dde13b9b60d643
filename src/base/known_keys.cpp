#include "base/known_keys.hpp"

#include <algorithm>
#include <vector>

#include "base/input_error.hpp"

namespace multigoal {

namespace {

// Levenshtein distance.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t k = 0; k <= b.size(); ++k) row[k] = k;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t k = 1; k <= b.size(); ++k) {
      const std::size_t substitute = diagonal + (a[i - 1] == b[k - 1] ? 0 : 1);
      diagonal = row[k];
      row[k] = std::min({row[k] + 1, row[k - 1] + 1, substitute});
    }
  }
  return row[b.size()];
}

}  // namespace

const char* nearest_key(std::string_view key, std::initializer_list<const char*> known) {
  const char* nearest = nullptr;
  std::size_t best = 3;
  for (const char* k : known) {
    const std::size_t d = edit_distance(key, k);
    if (d < best && d < key.size()) best = d, nearest = k;
  }
  return nearest;
}

void reject_unknown_keys(const nlohmann::json& object, std::initializer_list<const char*> known,
                         const std::string& prefix) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    if (std::any_of(known.begin(), known.end(), [&key](const char* k) { return key == k; })) continue;
    if (const char* nearest = nearest_key(key, known))
      throw InputError(prefix + key + ": unknown key (did you mean \"" + nearest + "\"?)");
    std::string list;
    for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw InputError(prefix + key + ": unknown key (expected " + list + ")");
  }
}

}  // namespace multigoal
