#pragma once
// The framing of the worker pool's tasks and replies (worker_pool.cpp): an 8-byte length
// in host byte order (both ends are processes of one machine), then that many bytes of
// JSON text. Kept apart from the pipes so that the fuzz harness
// (tests/fuzz/fuzz_worker_message.cpp) decodes with the very code the pool uses.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace multigoal {

constexpr std::size_t kMessageHeaderSize = sizeof(std::uint64_t);
// Larger lengths are a corrupt header, not a message to allocate for.
constexpr std::uint64_t kMaxMessageBodySize = std::uint64_t{1} << 34;

// Header and JSON text of `j`.
std::string encode_message(const nlohmann::json& j);
// The body length a header announces; nothing when `header` is not kMessageHeaderSize
// bytes or the length is over kMaxMessageBodySize.
std::optional<std::uint64_t> message_body_size(std::string_view header);
// One whole message, header and body and nothing after: false when the length is wrong
// or the body is not JSON (then `out` is left discarded or unchanged).
bool decode_message(std::string_view bytes, nlohmann::json& out);

}  // namespace multigoal
