#include "amsys/util/signals.hpp"

#include <atomic>
#include <csignal>
#include <thread>

namespace amsys::util {
namespace {
std::atomic<int> g_signal{0};
std::atomic<bool> g_requested{false};

extern "C" void on_shutdown_signal(int sig) {
  g_signal.store(sig);
  g_requested.store(true);
}
}  // namespace

void install_shutdown_handlers() {
  struct sigaction action {};
  action.sa_handler = on_shutdown_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool shutdown_requested() {
  return g_requested.load();
}
int shutdown_signal() {
  return g_signal.load();
}
void request_shutdown() {
  g_requested.store(true);
}

bool wait_for_shutdown(std::chrono::nanoseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!g_requested.load()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) return false;
    std::this_thread::sleep_for(
        std::min<std::chrono::nanoseconds>(end - now, std::chrono::milliseconds(10)));
  }
  return true;
}

}  // namespace amsys::util
