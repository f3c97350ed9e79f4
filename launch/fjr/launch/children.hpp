#pragma once
// Child processes of the launchers (`fjr run`, `fjr optimize`): spawning, polling, stopping.
//
// No child outlives its launcher: every child gets PR_SET_PDEATHSIG (SIGTERM), is put in a
// process group that the launcher kills at the end (SIGTERM, then SIGKILL), and inherits no
// descriptor beyond stdin/stdout/stderr (a child must never hold the launcher's DDS sockets);
// its stdout and stderr are the launcher's, so what it prints reaches the terminal directly.
#include <sys/types.h>

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/dds/dds.hpp"

namespace fjr {

struct Child {
  std::string node;        // "plant", "reference", "controller", "optimizer"
  std::int64_t lane = -1;  // -1: not a lane node
  pid_t pid = -1;
  bool exited = false;
  int status = 0;  // waitpid status once exited
};

// "plant node (lane 0, pid 123) was killed by signal 9 (SIGKILL)" / "... exited with code 3" /
// "... was stopped by signal 15 (SIGTERM) (it exited cleanly with code 143)" (a lane node's
// exit code after a stop signal, stopped_exit_code). The same for a child that ended during an
// episode, with " during the episode"; a lane node's code 0 then also says that a node exits 0
// only when its owner shuts it down.
std::string describe_exit_during_episode(const Child& c, std::uint32_t lane);
std::string describe_exit(const Child& c);
// The same with the lane given (for children whose lane field is not set).
std::string describe_exit(const Child& c, std::uint32_t lane);

// fork + exec of exe with args; the child joins process group pgid (0: a new group of its own,
// whose id is then the child's pid). Throws std::runtime_error when fork fails; an exec
// failure shows as exit code 127.
pid_t spawn_child(const std::string& exe, const std::vector<std::string>& args, pid_t pgid);

// Reaps the children that have exited (non-blocking).
void poll_children(std::vector<Child>& cs);
bool all_exited(std::vector<Child>& cs);
// True while the process is stopped (state T or t in /proc/PID/stat: SIGSTOP, a debugger).
bool is_stopped(pid_t pid);
// Polls until all have exited, `seconds` have passed, or every child left is stopped (it cannot
// exit before it is continued).
void wait_all(std::vector<Child>& cs, double seconds);
// Stops every child: waits grace_s (they were asked to shut down), then SIGTERM and SIGCONT (a
// stopped child then takes the SIGTERM), then SIGKILL, each for the whole process group pgid,
// then each straggler by pid; reaps them all.
void stop_children(std::vector<Child>& cs, pid_t pgid, double grace_s);

// Installs the stop handlers (install_stop_handlers) for its lifetime and restores the
// previous SIGINT/SIGTERM/SIGHUP dispositions afterwards.
class SignalScope {
 public:
  SignalScope();
  ~SignalScope();
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{}, old_hup_{};
};

// The DDS options of a scenario's `dds:` section, checked: a bad transport, a missing profile
// file or one that Fast DDS does not load (profile_problem), or a domain id out of range is an
// InputError naming the key (exit code 2).
DdsOptions dds_options_of(const Scenario& s);
// The node flags for those options: --domain D --transport T [--profile ABS] [--no-data-sharing]
// [--verbose when verbose or $FJR_NODE_VERBOSE is set]. Lane flags are added by the caller.
std::vector<std::string> node_flags(const DdsOptions& dds, bool verbose);

}  // namespace fjr
