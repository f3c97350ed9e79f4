#pragma once
// SIGINT/SIGTERM/SIGHUP as a request to stop: install_stop_handlers() makes them set a flag that
// every long loop polls (the in-process and continuous runners, the DDS nodes and launchers),
// so a run ends with a summary and DDS participants are deleted (no /dev/shm leftovers).
namespace fjr {

void install_stop_handlers();  // idempotent
bool stop_requested();
void request_stop();
int stop_signal();  // the signal that asked to stop, 0 if none

// The exit code of a program that a stop signal asked to stop and that then ended cleanly:
// 128 + sig, the code a shell gives a process the signal killed (SIGHUP 129, SIGINT 130,
// SIGTERM 143), so that it is never mistaken for success (the lane nodes, docs/distributed.md,
// "Failure behaviour").
inline int stopped_exit_code(int sig) {
  return 128 + sig;
}
// The stop signal (SIGHUP, SIGINT or SIGTERM) that exit code `code` stands for; 0 for any
// other code.
int signal_of_stopped_exit(int code);

}  // namespace fjr
