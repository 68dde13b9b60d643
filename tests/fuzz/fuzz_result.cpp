// libFuzzer harness of the result reader (docs/formats.md, Result): InputError or a
// result that survives its own round trip; anything else is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "json_mutator.hpp"
#include "solve/result.hpp"

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned seed) {
  return fuzz::mutate_json_text(data, size, max_size, seed);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  multigoal::Result result;
  try {
    result = multigoal::result_from_json(j);
  } catch (const multigoal::InputError&) {
    return 0;
  }
  try {
    multigoal::result_from_json(multigoal::result_to_json(result));
  } catch (const multigoal::InputError& e) {
    std::fprintf(stderr, "fuzz_result: a result read back from its own JSON was refused: %s\n", e.what());
    std::abort();
  }
  return 0;
}
