// libFuzzer harness of the worker pool's reply decoding (src/run/worker_message.hpp): the
// bytes a parent reads from a worker's pipe, then the "result" member as the searches
// read it (result_from_json). A decoded message must encode to one that decodes again.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "json_mutator.hpp"
#include "run/worker_message.hpp"
#include "solve/result.hpp"

// Mostly well-framed messages with a changed JSON body; libFuzzer's own mutations break
// the framing.
extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned seed) {
  std::minstd_rand rng(seed);
  nlohmann::json j;
  if (rng() % 4 == 0 || !multigoal::decode_message(std::string_view(reinterpret_cast<const char*>(data), size), j))
    return LLVMFuzzerMutate(data, size, max_size);
  for (unsigned n = 1 + rng() % 3; n > 0; --n) fuzz::mutate_node(j, rng);
  const std::string bytes = multigoal::encode_message(j);
  if (bytes.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, bytes.data(), bytes.size());
  return bytes.size();
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json reply;
  if (!multigoal::decode_message(std::string_view(reinterpret_cast<const char*>(data), size), reply)) return 0;
  nlohmann::json again;
  if (!multigoal::decode_message(multigoal::encode_message(reply), again) || again != reply) {
    std::fprintf(stderr, "fuzz_worker_message: a decoded message does not survive encode and decode\n");
    std::abort();
  }
  if (!reply.contains("result")) return 0;
  try {
    multigoal::result_from_json(reply.at("result"));
  } catch (const multigoal::InputError&) {
  }
  return 0;
}
