#include "app/common/interrupt.hpp"

#include <csignal>

namespace bc::app {
namespace {
// Written by the signal handler, so it has to live at namespace scope.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnInterrupt(int) { g_interrupted.store(true); }
}  // namespace

const std::atomic<bool>& InstallInterruptFlag() {
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  return g_interrupted;
}

}  // namespace bc::app
