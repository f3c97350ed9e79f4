#include "fjr/launch/children.hpp"

#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "fjr/core/stop.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/profile_check.hpp"

namespace fjr {

namespace fs = std::filesystem;

namespace {
std::string signal_text(int sig) {
  const char* n = sigabbrev_np(sig);
  return "signal " + std::to_string(sig) + (n ? std::string(" (SIG") + n + ")" : "");
}

std::string exit_text(const Child& c) {
  if (WIFSIGNALED(c.status)) return " was killed by " + signal_text(WTERMSIG(c.status));
  const int code = WEXITSTATUS(c.status);
  // A node that a stop signal asked to stop announces it, deletes its participant and exits
  // with 128 + the signal (stopped_exit_code).
  if (const int sig = signal_of_stopped_exit(code); sig != 0)
    return " was stopped by " + signal_text(sig) + " (it exited cleanly with code " +
           std::to_string(code) + ")";
  return " exited with code " + std::to_string(code);
}
}  // namespace

std::string describe_exit(const Child& c, std::uint32_t lane) {
  return c.node + " node (lane " + std::to_string(lane) + ", pid " + std::to_string(c.pid) + ")" +
         exit_text(c);
}

std::string describe_exit_during_episode(const Child& c, std::uint32_t lane) {
  // A lane node exits with code 0 only after its owner's Control(shutdown), which a launcher
  // never sends during an episode.
  if (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)
    return describe_exit(c, lane) +
           " during the episode, as it does only when its owner shuts it down";
  return describe_exit(c, lane) + " during the episode";
}

std::string describe_exit(const Child& c) {
  if (c.lane >= 0) return describe_exit(c, static_cast<std::uint32_t>(c.lane));
  return "fjr-" + c.node + " (pid " + std::to_string(c.pid) + ")" + exit_text(c);
}

// fork + exec with: its own process group (or pgid), PR_SET_PDEATHSIG, no inherited
// descriptors beyond stdio.
pid_t spawn_child(const std::string& exe, const std::vector<std::string>& args, pid_t pgid) {
  std::vector<std::string> all;
  all.push_back(exe);
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls from here on.
    setpgid(0, pgid);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(126);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
#ifdef SYS_close_range
    syscall(SYS_close_range, 3U, ~0U, 0U);
#else
    for (int fd = 3; fd < 4096; ++fd) close(fd);
#endif
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  setpgid(pid, pgid == 0 ? pid : pgid);  // both sides, so there is no race
  return pid;
}

void poll_children(std::vector<Child>& cs) {
  for (auto& c : cs) {
    if (c.exited || c.pid <= 0) continue;
    int st = 0;
    if (waitpid(c.pid, &st, WNOHANG) == c.pid) {
      c.exited = true;
      c.status = st;
    }
  }
}

bool all_exited(std::vector<Child>& cs) {
  poll_children(cs);
  for (auto& c : cs)
    if (!c.exited) return false;
  return true;
}

bool is_stopped(pid_t pid) {
  // /proc/PID/stat: "PID (COMM) S ...", COMM may hold spaces and parentheses: the state follows
  // the last ')'.
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return false;
  const auto close = line.rfind(')');
  if (close == std::string::npos || close + 2 >= line.size()) return false;
  const char state = line[close + 2];
  return state == 'T' || state == 't';
}

void wait_all(std::vector<Child>& cs, double seconds) {
  const auto dead = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  // A stopped child (SIGSTOP, a debugger) cannot exit until it is continued: once every child
  // left is one, waiting longer is pointless.
  auto only_stopped_left = [&] {
    for (const auto& c : cs)
      if (!c.exited && c.pid > 0 && !is_stopped(c.pid)) return false;
    return true;
  };
  while (!all_exited(cs) && std::chrono::steady_clock::now() < dead && !only_stopped_left())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

void stop_children(std::vector<Child>& cs, pid_t pgid, double grace_s) {
  if (cs.empty()) return;
  wait_all(cs, grace_s);
  if (!all_exited(cs) && pgid > 0) {
    kill(-pgid, SIGTERM);
    kill(-pgid, SIGCONT);  // a stopped child takes the SIGTERM only once it runs again
    wait_all(cs, 3.0);
  }
  if (!all_exited(cs) && pgid > 0) {
    kill(-pgid, SIGKILL);
    wait_all(cs, 2.0);
  }
  for (auto& c : cs)
    if (!c.exited && c.pid > 0) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &c.status, 0);
      c.exited = true;
    }
}

SignalScope::SignalScope() {
  sigaction(SIGINT, nullptr, &old_int_);
  sigaction(SIGTERM, nullptr, &old_term_);
  sigaction(SIGHUP, nullptr, &old_hup_);
  install_stop_handlers();
}

SignalScope::~SignalScope() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  sigaction(SIGHUP, &old_hup_, nullptr);
}

DdsOptions dds_options_of(const Scenario& s) {
  const std::string where = s.path.empty() ? "scenario" : s.path;
  DdsOptions dds;
  dds.domain_id = s.dds.domain_id;
  try {
    dds.transport = parse_transport(s.dds.transport);
  } catch (const DdsError&) {
    throw InputError(where, "dds.transport", "shm+udp, udp or shm", s.dds.transport);
  }
  dds.data_sharing = s.dds.data_sharing;
  if (!(s.dds.drop_data_percent >= 0 && s.dds.drop_data_percent <= 100))
    throw InputError(where, "dds.drop_data_percent", "a number in [0, 100]",
                     std::to_string(s.dds.drop_data_percent));
  dds.drop_data_percent = s.dds.drop_data_percent;
  dds.profile = s.dds.profile;
  dds.security = s.dds.security;
  if (!dds.profile.empty()) {
    const std::string file = dds.profile.substr(0, dds.profile.rfind('#'));
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw InputError(where, "dds.profile", "an existing Fast DDS XML profile file", dds.profile);
    if (const std::string p = profile_problem(dds.profile); !p.empty())
      throw InputError(where, "dds.profile", "a Fast DDS XML profile file that Fast DDS loads",
                       "\"" + dds.profile + "\": " + p);
  }
  dds.network = s.dds.network;
  if (const auto p = network_problem(dds.network))
    throw InputError(where, "dds.network." + p->key, p->expected, p->got);
  if (const std::string p = network_options_problem(dds); !p.empty())
    throw InputError(where, "dds.network", "settings that fit dds.transport and dds.profile", p);
  if (s.dds.domain_id < 0 || s.dds.domain_id > 232)
    throw InputError(where, "dds.domain_id", "an integer in [0, 232]",
                     std::to_string(s.dds.domain_id));
  return dds;
}

std::vector<std::string> node_flags(const DdsOptions& dds, bool verbose) {
  std::vector<std::string> args = {"--domain", std::to_string(dds.domain_id)};
  if (!dds.profile.empty()) {  // the profile sets the transports: --transport would be an error
    args.push_back("--profile");
    args.push_back(fs::absolute(dds.profile).string());
  } else {
    args.push_back("--transport");
    args.push_back(to_string(dds.transport));
  }
  if (!dds.security.empty()) {
    args.push_back("--security");
    args.push_back(fs::absolute(dds.security).string());
  }
  const NetworkOptions& n = dds.network;
  for (const auto& a : n.interfaces) args.insert(args.end(), {"--interface", a});
  for (const auto& a : n.peers) args.insert(args.end(), {"--peer", a});
  if (!n.discovery_server.empty())
    args.insert(args.end(), {"--discovery-server", n.discovery_server});
  if (!n.multicast) args.push_back("--no-multicast");
  if (n.max_participants_per_host > 0)
    args.insert(args.end(),
                {"--max-participants-per-host", std::to_string(n.max_participants_per_host)});
  args.push_back(dds.data_sharing ? "--data-sharing" : "--no-data-sharing");
  if (dds.drop_data_percent > 0) {
    std::ostringstream p;
    p.precision(17);
    p << dds.drop_data_percent;
    args.push_back("--drop-data-percent");
    args.push_back(p.str());
  }
  if (verbose || std::getenv("FJR_NODE_VERBOSE")) args.push_back("--verbose");
  return args;
}

}  // namespace fjr
