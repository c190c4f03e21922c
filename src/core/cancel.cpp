#include "core/cancel.hpp"

#include <atomic>
#include <csignal>

namespace liquefy::cancel {
namespace {
std::atomic<bool> g_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int signal_number) {
  if (g_requested.load()) {
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_requested.store(true);
}
}  // namespace

void install_signal_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool requested() { return g_requested.load(std::memory_order_relaxed); }
void request() { g_requested.store(true); }
void reset() { g_requested.store(false); }

}  // namespace liquefy::cancel
