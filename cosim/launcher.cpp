#include "fjr/launcher.hpp"

#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "fjr/dds.hpp"
#include "fjr/lane.hpp"

#ifndef FJR_NODE_BUILD_DIR
#define FJR_NODE_BUILD_DIR ""
#endif

namespace fjr {

namespace fs = std::filesystem;

std::string find_node(const std::string& name, const std::string& hint_dir) {
  std::vector<fs::path> dirs;
  if (!hint_dir.empty()) dirs.emplace_back(hint_dir);
  if (const char* e = std::getenv("FJR_NODE_DIR"); e && *e) dirs.emplace_back(e);
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(self.parent_path());
  if (std::strlen(FJR_NODE_BUILD_DIR) > 0) dirs.emplace_back(FJR_NODE_BUILD_DIR);
  std::string tried;
  for (const auto& d : dirs) {
    const fs::path p = d / name;
    if (access(p.c_str(), X_OK) == 0) return p.string();
    tried += (tried.empty() ? "" : ", ") + d.string();
  }
  throw std::runtime_error("cannot find the node program " + name + " (looked in " + tried +
                           "; set FJR_NODE_DIR)");
}

namespace {

struct Child {
  std::string node;
  pid_t pid = -1;
  bool exited = false;
  int status = 0;
};

std::string describe_exit(const Child& c, std::uint32_t lane) {
  std::string s = c.node + " node (lane " + std::to_string(lane) + ", pid " + std::to_string(c.pid) + ")";
  if (WIFSIGNALED(c.status)) {
    const int sig = WTERMSIG(c.status);
    const char* n = sigabbrev_np(sig);
    return s + " was killed by signal " + std::to_string(sig) + (n ? std::string(" (SIG") + n + ")" : "");
  }
  return s + " exited with code " + std::to_string(WEXITSTATUS(c.status));
}

// fork + exec with: its own process group (the first child's), PR_SET_PDEATHSIG, no
// inherited descriptors beyond stdio (a child must never hold the launcher's DDS sockets).
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, pid_t pgid) {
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

void wait_all(std::vector<Child>& cs, double seconds) {
  const auto dead = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!all_exited(cs) && std::chrono::steady_clock::now() < dead)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

// Stops every child: they were asked to shut down; then SIGTERM, then SIGKILL, each for the
// whole process group; reaps them all.
void stop_children(std::vector<Child>& cs, pid_t pgid, double grace_s) {
  if (cs.empty()) return;
  wait_all(cs, grace_s);
  if (!all_exited(cs) && pgid > 0) {
    kill(-pgid, SIGTERM);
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

// Installs the stop handlers for the duration of a run and restores the previous ones.
class SignalScope {
 public:
  SignalScope() {
    sigaction(SIGINT, nullptr, &old_int_);
    sigaction(SIGTERM, nullptr, &old_term_);
    sigaction(SIGHUP, nullptr, &old_hup_);
    install_stop_handlers();
  }
  ~SignalScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGHUP, &old_hup_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {}, old_hup_ {};
};

}  // namespace

EpisodeOutcome run_distributed(const Scenario& s, const TraceSink& sink,
                               const std::vector<std::uint32_t>& trace_members, int trace_every,
                               std::ostream& progress, const LaunchOptions& opt,
                               LaunchStats* stats) {
  // Bad input first, before any process starts (exit code 2 for the caller).
  DdsOptions dds;
  dds.domain_id = s.dds.domain_id;
  try {
    dds.transport = parse_transport(s.dds.transport);
  } catch (const DdsError&) {
    throw InputError(s.path.empty() ? "scenario" : s.path, "dds.transport", "shm+udp, udp or shm",
                     s.dds.transport);
  }
  dds.data_sharing = s.dds.data_sharing;
  dds.profile = s.dds.profile;
  if (!dds.profile.empty()) {
    const std::string file = dds.profile.substr(0, dds.profile.rfind('#'));
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw InputError(s.path.empty() ? "scenario" : s.path, "dds.profile",
                       "an existing Fast DDS XML profile file", dds.profile);
  }
  if (s.dds.domain_id < 0 || s.dds.domain_id > 232)
    throw InputError(s.path.empty() ? "scenario" : s.path, "dds.domain_id", "an integer in [0, 232]",
                     std::to_string(s.dds.domain_id));

  const std::vector<std::string> names = {"plant", "reference", "controller"};
  std::vector<std::string> exes;
  for (const auto& n : names) exes.push_back(find_node("fjr-" + n, opt.node_dir));

  std::vector<std::string> args = {"--lane", std::to_string(opt.lane), "--domain",
                                   std::to_string(dds.domain_id), "--transport",
                                   to_string(dds.transport)};
  if (!dds.profile.empty()) {
    args.push_back("--profile");
    args.push_back(fs::absolute(dds.profile).string());
  }
  if (!dds.data_sharing) args.push_back("--no-data-sharing");
  if (opt.verbose_nodes || std::getenv("FJR_NODE_VERBOSE")) args.push_back("--verbose");

  SignalScope signals;
  std::vector<Child> children;
  pid_t pgid = 0;
  EpisodeOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (std::size_t i = 0; i < names.size(); ++i) {
      Child c;
      c.node = names[i];
      c.pid = spawn(exes[i], args, pgid);
      if (pgid == 0) pgid = c.pid;
      children.push_back(c);
      if (opt.on_spawn) opt.on_spawn(c.node, c.pid);
    }
    progress << "fjr: lane " << opt.lane << " on domain " << dds.domain_id << " ("
             << to_string(dds.transport) << (dds.data_sharing ? "" : ", no data-sharing")
             << "): started plant " << children[0].pid << ", reference " << children[1].pid
             << ", controller " << children[2].pid << "\n";
    {
      Participant p(dds, "fjr-launcher-lane" + std::to_string(opt.lane));
      LaneClient client(p, opt.lane);
      ClientRunOptions co;
      co.ready_timeout_s = s.dds.ready_timeout_s;
      co.step_timeout_s = s.dds.step_timeout_s;
      co.trace_members = trace_members;
      co.trace_every = trace_every;
      co.progress = &progress;
      co.check = [&](Status& st) -> std::string {
        if (stop_requested()) {
          st = Status::timeout;
          const int sig = stop_signal();
          const char* n = sig ? sigabbrev_np(sig) : nullptr;
          return "interrupted by signal " + std::to_string(sig) + (n ? std::string(" (SIG") + n + ")" : "");
        }
        poll_children(children);
        for (const auto& c : children)
          if (c.exited) {
            st = Status::peer_lost;
            return describe_exit(c, opt.lane) + " during the episode";
          }
        return "";
      };
      ClientRunStats cs;
      out = client.run(s.episode, sink, co, &cs);
      client.shutdown_lane();
      if (stats) {
        stats->ready_s = cs.ready_s;
        stats->loop_wall_s = cs.loop_wall_s;
        stats->steps_done = cs.steps_done;
        stats->trace_rows = cs.trace_rows;
        stats->controller_resends = cs.controller_counters.resends();
        stats->controller_stale = cs.controller_counters.stale();
        stats->controller_duplicates = cs.controller_counters.duplicate();
      }
      // Children exit on the shutdown; give them a moment while our participant still lives
      // (so the shutdown sample is delivered), then the participant goes.
      wait_all(children, 2.0);
    }
    stop_children(children, pgid, 0.0);
  } catch (...) {
    stop_children(children, pgid, 0.0);
    throw;
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress << "fjr: lane " << opt.lane << " done in " << out.wall_s << " s\n";
  return out;
}

}  // namespace fjr
