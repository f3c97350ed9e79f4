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
#include "fjr/dds/security.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"

namespace fjr {

namespace fs = std::filesystem;

namespace {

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
  if (!dds.security.empty())
    for (std::string_view role :
         {names::kPlant, names::kReference, names::kController, names::kOptimizer})
      check_security_files(dds.security, std::string(role));
  const int nlanes = s.dds.lanes;
  if (nlanes < 1 || nlanes > 64)
    throw InputError(s.path.empty() ? "scenario" : s.path, "dds.lanes", "an integer in [1, 64]",
                     std::to_string(nlanes));
  // External roles (dds.external) run elsewhere: only the others are started, the optimiser
  // finds the lanes once the external nodes announce themselves, and nobody stops them
  // (fjr-optimizer --keep-lanes; the launcher stops its own children by signal).
  std::vector<std::string> roles, external;
  for (std::string_view r : names::kLaneRoles)
    (std::find(s.dds.external.begin(), s.dds.external.end(), r) != s.dds.external.end() ? external
                                                                                        : roles)
        .push_back(std::string(r));
  std::vector<std::string> exes;
  for (const auto& r : roles) exes.push_back(find_node("fjr-" + r));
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
      std::vector<std::string> args = {"--lane", std::to_string(l)};
      if (!scope.empty()) {
        args.push_back("--scope");
        args.push_back(scope);
      }
      if (!opt_prefix.empty()) {
        args.push_back("--owner");
        args.push_back(opt_prefix);
      }
      args.insert(args.end(), flags.begin(), flags.end());
      std::string pids;
      for (std::size_t r = 0; r < roles.size(); ++r) {
        Child c;
        c.node = roles[r];
        c.lane = l;
        c.pid = spawn_child(exes[r], args, lane_pgid);
        if (lane_pgid == 0) lane_pgid = c.pid;
        lanes_c.push_back(c);
        pids += (r ? ", " : "") + roles[r] + " " + std::to_string(c.pid);
      }
      progress << "fjr: lane " << l << " on domain " << dds.domain_id << " ("
               << to_string(dds.transport) << (dds.data_sharing ? "" : ", no data-sharing")
               << "): started " << (pids.empty() ? "nothing" : pids);
      for (const auto& e : external) progress << "; external " << e;
      progress << "; partition " << lane_partition(l, scope) << "\n";
    }
    if (dds.network.any() || !external.empty())
      progress << "fjr: DDS: " << describe_network(dds) << "\n";
    std::vector<std::string> oargs = {"--scenario", scenario_file.path(), "--out", job.dir};
    if (!scope.empty()) {
      oargs.push_back("--scope");
      oargs.push_back(scope);
    }
    if (!opt_prefix.empty()) {
      oargs.push_back("--guid-prefix");
      oargs.push_back(opt_prefix);
    }
    if (!s.path.empty()) {
      oargs.push_back("--origin");
      oargs.push_back(s.path);
    }
    // The nodes started here: for their lane and role the optimiser counts only these pids.
    for (const auto& c : lanes_c) {
      oargs.push_back("--lane-node");
      oargs.push_back(std::to_string(c.lane) + ":" + c.node + ":" + std::to_string(c.pid));
    }
    if (job.resume) oargs.push_back("--resume");
    if (!external.empty()) oargs.push_back("--keep-lanes");  // never stop external nodes
    if (!job.plots) oargs.push_back("--no-plot");
    if (lo.split) oargs.push_back("--split");
    if (lo.max_members > 0) {
      oargs.push_back("--max-members");
      oargs.push_back(std::to_string(lo.max_members));
    }
    Child oc;
    oc.node = names::kOptimizer;
    oc.pid = spawn_child(opt_exe, oargs, 0);
    opt_c.push_back(oc);
    progress << "fjr: started fjr-optimizer " << oc.pid << " (" << nlanes << " lane(s) expected)\n"
             << std::flush;

    // Supervision: the optimiser decides; lane nodes may die (it re-runs their episodes on the
    // other lanes) unless every lane is gone; a signal is forwarded to the optimiser, which
    // stops its episodes and writes its files.
    std::vector<bool> reported(lanes_c.size(), false);
    // The optimiser writes summary.json and then shuts its lanes down (Control(shutdown)),
    // the one thing after which a lane node exits with code 0.
    const auto opt_started = fs::file_time_type::clock::now();
    const auto summary_written = [&] {
      std::error_code ec;
      const auto t = fs::last_write_time(fs::path(job.dir) / "summary.json", ec);
      return !ec && t >= opt_started;
    };
    int abnormal = 0;
    bool forwarded = false, all_lanes_dead = false, term_sent = false, kill_sent = false;
    auto forwarded_at = t0, lanes_dead_at = t0;
    const double all_dead_grace = timeouts_of(s.dds).all_lanes_dead_grace_s();
    for (;;) {
      poll_children(opt_c);
      poll_children(lanes_c);
      if (opt_c[0].exited) break;
      // A lane node that exits with code 0 once the results are written was shut down by the
      // optimiser; any other exit, code 0 before the end included, is reported once.
      for (std::size_t i = 0; i < lanes_c.size(); ++i)
        if (lanes_c[i].exited && !reported[i]) {
          reported[i] = true;
          const int st = lanes_c[i].status;
          const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0;
          if (clean && summary_written()) continue;
          ++abnormal;
          progress << "\nfjr: " << describe_exit(lanes_c[i])
                   << (clean ? " before the optimisation ended (a lane node exits 0 only when its "
                               "owner shuts it down)"
                             : "")
                   << (nlanes > 1 ? " (the optimiser re-runs its episodes on the other lanes)" : "")
                   << "\n"
                   << std::flush;
        }
      if (!all_lanes_dead) {
        bool any = false;
        for (int l = 0; l < nlanes && !any; ++l) {
          bool whole = true;
          for (std::size_t r = 0; r < roles.size(); ++r)
            whole = whole && !lanes_c[l * roles.size() + r].exited;
          any = whole;
        }
        if (roles.empty()) any = true;  // every role external: the optimiser judges the lanes
        if (!any) {
          all_lanes_dead = true;
          lanes_dead_at = std::chrono::steady_clock::now();
          if (abnormal > 0) progress << "fjr: every lane has lost a node\n" << std::flush;
        }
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
