#pragma once
// The one table of exit codes of every fjr program (fjr, fjr-plant, fjr-reference,
// fjr-controller, fjr-optimizer, fjr-listen); docs/outputs.md, "Statuses and exit codes", is
// its text. Each code means one thing: a script can tell a typo from a forged sample, a lost
// node from a diverged plant, an internal error from any of them.
#include <csignal>

#include "fjr/core/spec.hpp"
#include "fjr/core/stop.hpp"

namespace fjr::exit_code {

inline constexpr int ok = 0;
inline constexpr int internal_error = 1;   // a bug or an unexpected failure (a C++ exception)
inline constexpr int usage = 2;            // bad input: a flag, a scenario key, a file
inline constexpr int peer_lost = 3;        // a node died or stopped answering, or timed out
inline constexpr int diverged = 4;         // a member's state left |x| < 1e6
inline constexpr int deadline_missed = 5;  // real time: a deadline missed, the watchdog fired
inline constexpr int rejected = 6;         // the trust checks refused a member's input
// A program that a stop signal asked to stop and that then ended cleanly: 128 + the signal
// (SIGINT 130, SIGTERM 143, SIGHUP 129), as a shell reports a process that signal killed.
inline constexpr int interrupted = 128 + SIGINT;
inline int interrupted_by(int sig) {
  return stopped_exit_code(sig == 0 ? SIGINT : sig);
}

// The exit code of a run's overall status.
constexpr int of(Status s) {
  switch (s) {
    case Status::ok:
      return ok;
    case Status::invalid_input:
      return usage;
    case Status::rejected:
      return rejected;
    case Status::peer_lost:
    case Status::timeout:
      return peer_lost;
    case Status::diverged:
      return diverged;
    case Status::deadline_missed:
      return deadline_missed;
  }
  return internal_error;  // a value outside the enumeration
}

// Whether `code` is one of the table's (what a launcher passes on from its child).
constexpr bool known(int code) {
  return (code >= ok && code <= rejected) || code == 128 + SIGHUP || code == 128 + SIGINT ||
         code == 128 + SIGTERM;
}

}  // namespace fjr::exit_code
