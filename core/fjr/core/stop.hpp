#pragma once
// SIGINT/SIGTERM/SIGHUP as a request to stop: install_stop_handlers() makes them set a flag that
// every long loop polls (the in-process and continuous runners, the DDS nodes and launchers),
// so a run ends with a summary and DDS participants are deleted (no /dev/shm leftovers).
namespace fjr {

void install_stop_handlers();  // idempotent
bool stop_requested();
void request_stop();
int stop_signal();  // the signal that asked to stop, 0 if none

}  // namespace fjr
