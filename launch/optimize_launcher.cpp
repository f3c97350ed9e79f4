#include "fjr/launch/optimize_launcher.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "fjr/config/resolved.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/names.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/lane_exits.hpp"
#include "fjr/launch/lane_launch.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/wire/wire_convert.hpp"

namespace fjr {

namespace fs = std::filesystem;

namespace {

// How long a lane node's exit 0 waits for fjr-optimizer to end by itself (lane_exits.hpp): it
// shuts its lanes down (waiting up to 1 s for their announcements) and then exits.
constexpr std::int64_t kLaneExitHoldNs = 10'000'000'000;

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The scenario as the optimiser node reads it: the resolved YAML (every default and override
// filled in), so that its scenario.resolved.yaml is the same as the launcher's. It lives in the
// output directory (DIR/optimizer-scenario.yaml, removed when the launcher ends), not in the temp
// folder: a launcher killed with SIGKILL leaves it there, where the next run into DIR replaces it.
class ScenarioFile {
 public:
  ScenarioFile(const Scenario& s, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      throw InputError("command line", "--out", "a directory that can be created", dir);
    path_ = (fs::path(dir) / "optimizer-scenario.yaml").string();
    std::ofstream f(path_, std::ios::trunc);
    f << resolved_yaml(s);
    if (!f.flush()) throw InputError("command line", "--out", "a writable directory", dir);
  }
  ~ScenarioFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// fjr-optimizer's arguments: the resolved scenario, the user's file (--origin), the output and
// the job's flags, the run's scope and the optimiser's GUID prefix (when not empty), and the
// nodes started here: for their lane and role the optimiser counts only these pids. With an
// external node it never stops the lanes (--keep-lanes).
std::vector<std::string> optimizer_args(const std::string& scenario_file, const std::string& origin,
                                        const OptimizeJob& job, const OptimizeLaunchOptions& lo,
                                        const std::string& scope, const std::string& prefix,
                                        const std::vector<Child>& lane_nodes, bool external) {
  std::vector<std::string> a = {"--scenario", scenario_file, "--out", job.dir};
  if (!scope.empty()) a.insert(a.end(), {"--scope", scope});
  if (!prefix.empty()) a.insert(a.end(), {"--guid-prefix", prefix});
  if (!origin.empty()) a.insert(a.end(), {"--origin", origin});
  for (const auto& c : lane_nodes)
    a.insert(a.end(),
             {"--lane-node", std::to_string(c.lane) + ":" + c.node + ":" + std::to_string(c.pid)});
  if (job.resume) a.push_back("--resume");
  if (external) a.push_back("--keep-lanes");
  if (!job.plots) a.push_back("--no-plot");
  if (lo.split) a.push_back("--split");
  if (lo.max_members > 0) a.insert(a.end(), {"--max-members", std::to_string(lo.max_members)});
  return a;
}

// Whether no lane has all of its nodes left (never, when every role is external: the
// optimiser judges the lanes then). lanes_c: nroles nodes per lane, lane by lane.
bool every_lane_lost_a_node(const std::vector<Child>& lanes_c, int nlanes, std::size_t nroles) {
  if (nroles == 0) return false;
  for (int l = 0; l < nlanes; ++l) {
    bool whole = true;
    for (std::size_t r = 0; r < nroles; ++r) whole = whole && !lanes_c[l * nroles + r].exited;
    if (whole) return false;
  }
  return true;
}

// Supervision until fjr-optimizer exits: the optimiser decides; lane nodes may die (it re-runs
// their episodes on the other lanes) and their abnormal exits are reported, decided from exit
// codes (lane_exits.hpp: an exit 0 is held until the optimiser's own exit says whether it was
// its shutdown); a stop signal is forwarded to the optimiser, which stops its episodes and
// writes its files; an optimiser that does not stop by itself is stopped (15 s after a
// forwarded signal, all_dead_grace after every lane lost a node). Returns whether a signal was
// forwarded.
bool supervise(std::vector<Child>& opt_c, std::vector<Child>& lanes_c, int nlanes,
               std::size_t nroles, double all_dead_grace, std::ostream& progress) {
  std::vector<bool> reported(lanes_c.size(), false);
  LaneExitJudge judge(lanes_c.size(), kLaneExitHoldNs);
  const auto report = [&](std::size_t i, bool exit0) {
    progress << "\nfjr: " << describe_exit(lanes_c[i])
             << (exit0 ? " before the optimisation ended (a lane node exits 0 only when its "
                         "owner shuts it down)"
                       : "")
             << (nlanes > 1 ? " (the optimiser re-runs its episodes on the other lanes)" : "")
             << "\n"
             << std::flush;
  };
  bool forwarded = false, all_lanes_dead = false, term_sent = false, kill_sent = false;
  auto forwarded_at = std::chrono::steady_clock::now(), lanes_dead_at = forwarded_at;
  for (;;) {
    poll_children(opt_c);
    poll_children(lanes_c);
    if (opt_c[0].exited) break;
    const std::int64_t now = monotonic_ns();
    for (std::size_t i = 0; i < lanes_c.size(); ++i)
      if (lanes_c[i].exited && !reported[i]) {
        reported[i] = true;
        if (judge.lane_exited(i, lanes_c[i].status, now)) report(i, false);
      }
    for (std::size_t i : judge.overdue(now)) report(i, true);
    if (!all_lanes_dead && every_lane_lost_a_node(lanes_c, nlanes, nroles)) {
      all_lanes_dead = true;
      lanes_dead_at = std::chrono::steady_clock::now();
      if (judge.abnormal() > 0) progress << "fjr: every lane has lost a node\n" << std::flush;
    }
    if (stop_requested() && !forwarded) {
      forwarded = true;
      forwarded_at = std::chrono::steady_clock::now();
      kill(opt_c[0].pid, stop_signal() ? stop_signal() : SIGINT);
    }
    // The optimiser should stop by itself; if it does not, it is stopped.
    const bool overdue = (forwarded && since(forwarded_at) > 15.0) ||
                         (all_lanes_dead && since(lanes_dead_at) > all_dead_grace);
    if (overdue && !term_sent) {
      term_sent = true;
      progress << "fjr: fjr-optimizer (pid " << opt_c[0].pid
               << ") does not stop: sending SIGTERM\n";
      kill(opt_c[0].pid, SIGTERM);
    } else if (overdue && term_sent && !kill_sent &&
               since(forwarded ? forwarded_at : lanes_dead_at) >
                   (forwarded ? 20.0 : all_dead_grace + 5.0)) {
      kill_sent = true;
      kill(opt_c[0].pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (std::size_t i : judge.optimizer_exited(opt_c[0].status)) report(i, true);
  return forwarded;
}

}  // namespace

int run_optimize_distributed(const Scenario& scenario, const OptimizeJob& job,
                             std::ostream& progress, const OptimizeLaunchOptions& lo) {
  Scenario s = scenario;
  // Initial peers must reach every participant of a host: 3 per lane plus the optimiser.
  NetworkOptions& net = s.dds.network;
  if (net.any() && net.max_participants_per_host == 0 &&
      participants_for_lanes(s.dds.lanes) > kDefaultParticipantsPerHost)
    net.max_participants_per_host = std::min(120, participants_for_lanes(s.dds.lanes));
  // Bad input first, before any process starts (exit code 2 for the caller).
  const DdsOptions dds = dds_options_of(s);
  check_lane_security(dds, names::kOptimizer);
  const int nlanes = s.dds.lanes;
  if (nlanes < 1 || nlanes > 64)
    throw InputError(s.path.empty() ? "scenario" : s.path, "dds.lanes", "an integer in [1, 64]",
                     std::to_string(nlanes));
  // External roles (dds.external) run elsewhere: only the others are started, the optimiser
  // finds the lanes once the external nodes announce themselves, and nobody stops them
  // (fjr-optimizer --keep-lanes; the launcher stops its own children by signal).
  const LaneRoles lr = lane_roles(s);
  const std::vector<std::string>& roles = lr.started;
  const std::vector<std::string>& external = lr.external;
  const std::string opt_exe = find_node("fjr-optimizer");
  const ScenarioFile scenario_file(s, job.dir);
  const std::vector<std::string> flags = node_flags(dds, false);
  // The run's own partitions, and the lanes' owner: fjr-optimizer, with a GUID prefix chosen
  // here so that the lanes, started first, can be told it (docs/wire.md, "Who a lane obeys").
  // External nodes (started by hand, without a scope) live in the unscoped partitions.
  const std::string scope = external.empty() ? random_scope() : std::string();
  // (Not with DDS-Security, whose plugins adjust the prefix: the lanes are then claimed.)
  const std::string opt_prefix = dds.security.empty() ? make_guid_prefix(dds) : "";

  SignalScope signals;
  std::vector<Child> lanes_c;  // lane nodes: one process group
  std::vector<Child> opt_c;    // the optimiser: a group of its own (it is stopped first)
  pid_t lane_pgid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto stop_all = [&] {
    if (!opt_c.empty()) stop_children(opt_c, opt_c[0].pid, 0.0);
    stop_children(lanes_c, lane_pgid, 0.0);
  };
  int code = exit_code::internal_error;
  try {
    for (int l = 0; l < nlanes; ++l) {
      const auto lane = static_cast<std::uint32_t>(l);
      const std::string what = spawn_lane(lr, lane, lane_node_args(lane, scope, opt_prefix, flags),
                                          nullptr, nullptr, lane_pgid, lanes_c);
      progress << lane_started_text(lane, dds, what, external) << "; partition "
               << lane_partition(l, scope) << "\n";
    }
    if (dds.network.any() || !external.empty())
      progress << "fjr: DDS: " << describe_network(dds) << "\n";
    const std::vector<std::string> oargs = optimizer_args(
        scenario_file.path(), s.path, job, lo, scope, opt_prefix, lanes_c, !external.empty());
    Child oc;
    oc.node = names::kOptimizer;
    oc.pid = spawn_child(opt_exe, oargs, 0);
    opt_c.push_back(oc);
    progress << "fjr: started fjr-optimizer " << oc.pid << " (" << nlanes << " lane(s) expected)\n"
             << std::flush;

    const bool forwarded = supervise(opt_c, lanes_c, nlanes, roles.size(),
                                     timeouts_of(s.dds).all_lanes_dead_grace_s(), progress);
    // The optimiser's exit code is the run's (one table: fjr/core/exit_codes.hpp); killed by a
    // signal it is a lost peer, and a code outside the table is an internal error.
    const Child& o = opt_c[0];
    if (WIFSIGNALED(o.status)) {
      progress << "\nfjr: " << describe_exit(o) << "\n";
      code = exit_code::peer_lost;
    } else {
      code = WEXITSTATUS(o.status);
      if (!exit_code::known(code)) {
        progress << "\nfjr: " << describe_exit(o) << "\n";
        code = exit_code::internal_error;
      }
    }
    if (stop_requested()) code = exit_code::interrupted_by(stop_signal());
    // The optimiser asked the lanes to shut down; give them a moment, then stop them.
    stop_children(lanes_c, lane_pgid, !external.empty() ? 0.0 : (forwarded ? 0.5 : 2.0));
  } catch (...) {
    stop_all();
    throw;
  }
  stop_all();
  progress << "fjr: optimize finished in " << since(t0) << " s (exit code " << code << ")\n";
  return code;
}

}  // namespace fjr
