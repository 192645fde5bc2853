#include <csignal>

#include "commands.hpp"

namespace agronav::cli {
namespace {

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

// The first signal asks; a second one (the user insists) ends the process at once.
extern "C" void RequestInterrupt(int signal) {
  if (g_interrupted.exchange(true)) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

const std::atomic<bool>* CatchInterrupts() {
  std::signal(SIGINT, RequestInterrupt);
  std::signal(SIGTERM, RequestInterrupt);
  return &g_interrupted;
}

}  // namespace agronav::cli
