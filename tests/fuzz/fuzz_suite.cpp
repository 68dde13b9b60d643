// libFuzzer harness of the benchmark suite reader (reports/bench/bench_suite.hpp).
// Relative instance files resolve against the repository's suite folder, as load_suite
// does for instances/suites/*.json, so that the seed suites load their real instances.

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "json_mutator.hpp"
#include "reports/bench/bench_suite.hpp"

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned seed) {
  return fuzz::mutate_json_text(data, size, max_size, seed);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    multigoal::suite_from_json(j, MULTIGOAL_SUITES_DIR, text);
  } catch (const multigoal::InputError&) {
  }
  return 0;
}
