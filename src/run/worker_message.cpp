#include "run/worker_message.hpp"

#include <cstring>

namespace multigoal {

std::string encode_message(const nlohmann::json& j) {
  // Replaced rather than thrown: a reply must reach the parent even when a handler's
  // error message (the "worker_error" reply) carries bytes that are not UTF-8.
  const std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::uint64_t size = text.size();
  std::string bytes(kMessageHeaderSize, '\0');
  std::memcpy(bytes.data(), &size, sizeof size);
  bytes += text;
  return bytes;
}

std::optional<std::uint64_t> message_body_size(std::string_view header) {
  if (header.size() != kMessageHeaderSize) return std::nullopt;
  std::uint64_t size = 0;
  std::memcpy(&size, header.data(), sizeof size);
  if (size > kMaxMessageBodySize) return std::nullopt;
  return size;
}

bool decode_message(std::string_view bytes, nlohmann::json& out) {
  if (bytes.size() < kMessageHeaderSize) return false;
  const std::optional<std::uint64_t> size = message_body_size(bytes.substr(0, kMessageHeaderSize));
  if (!size || *size != bytes.size() - kMessageHeaderSize) return false;
  out = nlohmann::json::parse(bytes.substr(kMessageHeaderSize), nullptr, /*allow_exceptions=*/false);
  return !out.is_discarded();
}

}  // namespace multigoal
