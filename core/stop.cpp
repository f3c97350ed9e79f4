#include "fjr/core/stop.hpp"

#include <atomic>
#include <csignal>
#include <initializer_list>

namespace fjr {

namespace {
std::atomic<int> g_stop_signal{0};
std::atomic<bool> g_stop{false};
extern "C" void fjr_on_stop_signal(int sig) {
  g_stop_signal.store(sig);
  g_stop.store(true);
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = fjr_on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
}

bool stop_requested() {
  return g_stop.load();
}
void request_stop() {
  g_stop.store(true);
}
int stop_signal() {
  return g_stop_signal.load();
}

int signal_of_stopped_exit(int code) {
  for (int sig : {SIGHUP, SIGINT, SIGTERM})
    if (code == stopped_exit_code(sig)) return sig;
  return 0;
}

}  // namespace fjr
