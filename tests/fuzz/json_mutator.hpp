#pragma once
// Structure-aware mutation for the JSON harnesses. libFuzzer's byte mutations mostly break
// the JSON syntax, or nudge a digit; the readers' edge cases are whole values in the right
// place (a limit of 1e300, a float where an integer is due, a key missing, an array grown).
// Half the mutations here parse the input, change one node and write it back; the rest
// are libFuzzer's own, which still find the syntax and the string cases.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace fuzz {

inline nlohmann::json edge_value(std::minstd_rand& rng) {
  static const char* const kValues[] = {
      "0",    "-0",    "1",       "-1",      "0.5",        "1e300",      "-1e300",     "1e-320",
      "2147483648",    "-2147483649",      "4294967297", "18446744073709551615", "-9223372036854775808",
      "true", "false", "null",    "\"\"",    "\"up\"",     "\"down\"",   "[]",         "{}",
      "[0, 0]",        "[[0, 1], [0, 1]]", "[[-1e300, 1e300], [-1e300, 1e300]]"};
  return nlohmann::json::parse(kValues[rng() % std::size(kValues)]);
}

inline void collect(nlohmann::json& j, std::vector<nlohmann::json*>& nodes) {
  nodes.push_back(&j);
  if (j.is_structured())
    for (auto& child : j) collect(child, nodes);
}

// One change to one node of `j`.
inline void mutate_node(nlohmann::json& j, std::minstd_rand& rng) {
  std::vector<nlohmann::json*> nodes;
  collect(j, nodes);
  nlohmann::json& node = *nodes[rng() % nodes.size()];
  switch (rng() % 5) {
    case 0:
      node = edge_value(rng);
      break;
    case 1:
      node = *nodes[rng() % nodes.size()];  // a copy is taken first, so an ancestor is fine
      break;
    case 2:
      if (node.is_object() && !node.empty()) node.erase(std::next(node.begin(), rng() % node.size()));
      else if (node.is_array() && !node.empty()) node.erase(node.begin() + rng() % node.size());
      break;
    case 3:
      if (node.is_array() && !node.empty()) node.push_back(node[rng() % node.size()]);
      break;
    case 4:
      if (node.is_number()) {
        static const double kFactors[] = {-1.0, 0.5, 2.0, 1e-9, 1e9, 1e300};
        node = node.get<double>() * kFactors[rng() % std::size(kFactors)];
      }
      break;
  }
}

// For LLVMFuzzerCustomMutator.
inline std::size_t mutate_json_text(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed) {
  std::minstd_rand rng(seed);
  if (rng() % 2 == 0) return LLVMFuzzerMutate(data, size, max_size);
  nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return LLVMFuzzerMutate(data, size, max_size);
  for (unsigned n = 1 + rng() % 3; n > 0; --n) mutate_node(j, rng);
  const std::string text = j.dump();
  if (text.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, text.data(), text.size());
  return text.size();
}

}  // namespace fuzz
