#include "base/run_control.hpp"

#include <chrono>

namespace multigoal {

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

StopToken::StopToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}

namespace {
// Static storage, so that the handler touches nothing that could be half-made.
std::atomic<bool> signal_flag{false};
}  // namespace

const StopToken& StopToken::signals() {
  // A shared_ptr that does not own the flag: it lives as long as the process.
  static const StopToken token(std::shared_ptr<std::atomic<bool>>(&signal_flag, [](std::atomic<bool>*) {}));
  return token;
}

void StopToken::signal_stop() { signal_flag.store(true); }

}  // namespace multigoal
