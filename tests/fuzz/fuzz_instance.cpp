// libFuzzer harness of the instance reader (docs/formats.md, Instance): any bytes either
// are refused with InputError or give an instance that survives its own round trip.
// Anything else (another exception, a crash, a sanitizer report) is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "json_mutator.hpp"
#include "model/instance.hpp"

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned seed) {
  return fuzz::mutate_json_text(data, size, max_size, seed);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  multigoal::Instance instance;
  try {
    instance = multigoal::instance_from_json(j);
  } catch (const multigoal::InputError&) {
    return 0;
  }
  // An accepted instance is trusted downstream: what it writes must read back, and
  // instance.hpp promises a start configuration for it.
  try {
    const nlohmann::json written = multigoal::instance_to_json(instance);
    if (multigoal::instance_to_json(multigoal::instance_from_json(written)) != written) {
      std::fprintf(stderr, "fuzz_instance: instance_to_json does not round-trip\n");
      std::abort();
    }
    multigoal::start_configuration(instance);
  } catch (const multigoal::InputError& e) {
    std::fprintf(stderr, "fuzz_instance: an accepted instance was refused later: %s\n", e.what());
    std::abort();
  }
  return 0;
}
