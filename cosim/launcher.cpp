#include "fjr/cosim/launcher.hpp"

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

#include "fjr/cosim/children.hpp"
#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/lane.hpp"
#include "fjr/cosim/security.hpp"
#include "fjr/cosim/shm_cleanup.hpp"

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

EpisodeOutcome run_distributed(const Scenario& s, const TraceSink& sink,
                               const std::vector<std::uint32_t>& trace_members, int trace_every,
                               std::ostream& progress, const LaunchOptions& opt,
                               LaunchStats* stats) {
  // Bad input first, before any process starts (exit code 2 for the caller).
  const DdsOptions dds = dds_options_of(s);
  // Bad security files stop the run before any node starts (each node checks its own too).
  if (!dds.security.empty())
    for (const char* role : {"plant", "reference", "controller", "launcher"})
      check_security_files(dds.security, role);
  clean_stale_shm();  // leftovers of killed processes never break this run

  const std::vector<std::string> names = {"plant", "reference", "controller"};
  std::vector<std::string> exes;
  for (const auto& n : names) exes.push_back(find_node("fjr-" + n, opt.node_dir));

  // The run's own partitions (scope) and the nodes' owner: this launcher's participant, whose
  // GUID Fast DDS fixes before it is enabled (lane.hpp, "Ownership and pinned peers").
  const std::string scope = random_scope();
  Participant p(dds, "fjr-launcher-lane" + std::to_string(opt.lane), true);
  // With DDS-Security the plugins adjust the GUID prefix when the participant is enabled, so
  // the nodes are not told an owner: they are free-standing in the run's scope and the client
  // claims them (authentication already keeps other participants out).
  std::vector<std::string> args = {"--lane", std::to_string(opt.lane), "--scope", scope};
  if (dds.security.empty()) {
    args.push_back("--owner");
    args.push_back(p.prefix_hex());
  }
  for (auto& f : node_flags(dds, opt.verbose_nodes)) args.push_back(f);

  SignalScope signals;
  std::vector<Child> children;
  pid_t pgid = 0;
  EpisodeOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (std::size_t i = 0; i < names.size(); ++i) {
      Child c;
      c.node = names[i];
      std::vector<std::string> a = args;
      if (names[i] == "controller")
        a.insert(a.end(), opt.controller_args.begin(), opt.controller_args.end());
      c.pid = spawn_child(exes[i], a, pgid);
      if (pgid == 0) pgid = c.pid;
      children.push_back(c);
      if (opt.on_spawn) opt.on_spawn(c.node, c.pid);
    }
    progress << "fjr: lane " << opt.lane << " on domain " << dds.domain_id << " ("
             << to_string(dds.transport) << (dds.data_sharing ? "" : ", no data-sharing")
             << "): started plant " << children[0].pid << ", reference " << children[1].pid
             << ", controller " << children[2].pid << "; partitions "
             << lane_partition(opt.lane, scope) << ", " << status_partition(scope) << "\n";
    {
      LaneClient client(p, opt.lane, scope);
      p.enable();
      ClientRunOptions co;
      co.timeouts = timeouts_of(s.dds);
      co.trace_members = trace_members;
      co.trace_every = trace_every;
      co.progress = &progress;
      co.check = [&](Status& st) -> std::string {
        if (stop_requested()) {
          st = Status::timeout;
          const int sig = stop_signal();
          const char* n = sig ? sigabbrev_np(sig) : nullptr;
          return "interrupted by signal " + std::to_string(sig) +
                 (n ? std::string(" (SIG") + n + ")" : "");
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
    p.close();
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
