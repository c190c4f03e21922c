#include "core/cancel.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <ctime>

namespace liquefy::cancel {
namespace {
std::atomic<bool> g_requested{false};
std::atomic<long long> g_first_signal_ns{0};
std::atomic<int> g_finalising{0};
std::atomic<bool> g_exit_on_repeat{true};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
static_assert(std::atomic<long long>::is_always_lock_free,
              "the signal handler needs lock-free time");

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

extern "C" void on_signal(int /*signal_number*/) {
  const long long now = monotonic_ns();
  if (!g_requested.exchange(true)) {
    g_first_signal_ns.store(now);
    return;
  }
  const long long grace = static_cast<long long>(kRepeatGraceSeconds * 1e9);
  if (!g_exit_on_repeat.load() || now - g_first_signal_ns.load() < grace || g_finalising.load() > 0)
    return;
  static const char note[] =
      "\nliquefy: second interrupt: stopping without finalising the output (exit 4)\n";
  (void)!::write(STDERR_FILENO, note, sizeof note - 1);
  ::_exit(kExitAbandoned);
}
}  // namespace

void install_signal_handler() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}
bool requested() {
  return g_requested.load(std::memory_order_relaxed);
}
void request() {
  if (!g_requested.exchange(true)) g_first_signal_ns.store(monotonic_ns());
}
void reset() {
  g_requested.store(false);
}
void set_exit_on_repeat(bool enabled) {
  g_exit_on_repeat.store(enabled);
}

Finalising::Finalising() {
  g_finalising.fetch_add(1);
}
Finalising::~Finalising() {
  g_finalising.fetch_sub(1);
}

}  // namespace liquefy::cancel
