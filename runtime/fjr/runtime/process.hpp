#pragma once
// Child programs started from an argument vector (posix_spawnp), never through a shell: no
// argument is ever parsed, split or expanded, so paths with spaces, quotes, `;`, `$()` or
// newlines reach the program as they are.
#include <string>
#include <vector>

namespace fjr {

struct ProgramResult {
  bool started = false;          // false: the program could not be started (see `error`)
  bool timed_out = false;        // killed (SIGKILL) after the time limit
  int wait_status = 0;           // as from waitpid
  std::string error;             // why it could not be started
  std::string stderr_tail;       // the last lines the program wrote on stderr (at most ~2 kB)
  bool ok() const;               // started, not timed out, exited with code 0
  std::string describe() const;  // "exited with code 1: <last stderr line>", "timed out ...", ...
};

// Runs argv[0] (searched in PATH when it has no '/') with argv[1..] as its arguments, stdin and
// stdout on /dev/null, stderr captured; waits at most `timeout_s` seconds, then kills it.
ProgramResult run_program(const std::vector<std::string>& argv, double timeout_s);

}  // namespace fjr
