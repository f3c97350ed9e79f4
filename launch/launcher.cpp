#include "fjr/launch/launcher.hpp"

#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include "fjr/core/names.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/dds/shm_cleanup.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/lane_watch.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/lane_launch.hpp"
#include "fjr/ros2/mirror.hpp"
#include "fjr/wire/wire_convert.hpp"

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

// names::kLaneRoles as C strings.
constexpr const char* kRoles[] = {names::kPlant.data(), names::kReference.data(),
                                  names::kController.data()};
static_assert(std::size(kRoles) == names::kLaneRoles.size());
constexpr std::uint64_t kResendWarnPerSecond = 20;  // re-sent step messages per second

nlohmann::json counters_json(const wire::CounterSet& c) {
  return {{"received", c.received()},   {"accepted", c.accepted()},
          {"resends", c.resends()},     {"duplicate", c.duplicate()},
          {"stale", c.stale()},         {"foreign", c.foreign()},
          {"nonfinite", c.nonfinite()}, {"bad_version", c.bad_version()},
          {"malformed", c.malformed()}};
}

std::uint8_t wire_role_of(const std::string& role) {
  for (std::uint8_t r : topics::kNodeRoles)
    if (role == role_name(r)) return r;
  return wire::ROLE_NONE;
}

// What the lane's client and status watcher ignored (ClientIgnored, LaneWatch::ignored).
nlohmann::json ignored_json(const ClientIgnored& c, std::uint64_t watched) {
  return {{"claim_answers", c.claim_answers},
          {"acks", c.acks},
          {"results", c.results},
          {"trace", c.trace},
          {"status", c.status},
          {"watcher", watched},
          {"wrong_role", c.wrong_role},
          {"first_writer", c.first_writer}};
}
std::string ignored_text(const ClientIgnored& c, std::uint64_t watched) {
  std::string t = "claim answers " + std::to_string(c.claim_answers) + ", acks " +
                  std::to_string(c.acks) + ", results " + std::to_string(c.results) +
                  ", trace chunks " + std::to_string(c.trace) + ", status " +
                  std::to_string(c.status) + ", wrong role " + std::to_string(c.wrong_role) +
                  "; status watcher (status, progress acks) " + std::to_string(watched);
  if (!c.first_writer.empty()) t += "; first from writer " + c.first_writer;
  return t;
}

nlohmann::json transports_json(const DdsOptions& d) {
  nlohmann::json t = nlohmann::json::array();
  if (!d.profile.empty()) {
    t.push_back("profile " + d.profile);
  } else if (d.drop_data_percent > 0) {
    t.push_back("udpv4 (lossy test transport)");
  } else {
    if (d.transport != Transport::udp) t.push_back("shm");
    if (d.transport != Transport::shm) t.push_back("udpv4");
  }
  return t;
}

// pacing.scheduling and pacing.spin_us as the node flags (node_cli.cpp); none in lock step.
std::vector<std::string> scheduling_flags(const PacingSpec& p, bool plant) {
  std::vector<std::string> f;
  if (p.mode != PacingMode::realtime) return f;
  const SchedulingSpec& sc = p.scheduling;
  if (sc.policy != SchedPolicy::other) {
    f.insert(f.end(), {"--sched-policy", to_string(sc.policy), "--sched-priority",
                       std::to_string(sc.priority)});
  }
  if (!sc.cpus.empty()) {
    std::string list;
    for (int c : sc.cpus) list += (list.empty() ? "" : ",") + std::to_string(c);
    f.insert(f.end(), {"--sched-cpu", list});
  }
  if (sc.lock_memory) f.push_back("--lock-memory");
  if (plant && p.spin_ns > 0) f.insert(f.end(), {"--spin-us", std::to_string(p.spin_ns / 1000)});
  return f;
}

// The lane's numbers after the episode: the client's (ClientRunStats) and summary.json's
// `transport` entry (hosts, transports, ready and step times, every node's counters).
void fill_stats(LaunchStats& st_out, const ClientRunStats& cs, LaneWatch& watch,
                const ClientIgnored& ignored, const LaneRoles& lr, const DdsOptions& dds,
                std::uint32_t lane, double attach_s, std::uint64_t malformed) {
  st_out.ready_s = cs.ready_s;
  st_out.loop_wall_s = cs.loop_wall_s;
  st_out.steps_done = cs.steps_done;
  st_out.step_median_ns = cs.step_median_ns;
  st_out.step_p99_ns = cs.step_p99_ns;
  st_out.trace_rows = cs.trace_rows;
  st_out.controller_resends = cs.controller_counters.resends();
  st_out.controller_stale = cs.controller_counters.stale();
  st_out.controller_duplicates = cs.controller_counters.duplicate();
  const StepTimes st = watch.step_times();
  nlohmann::json nodes = nlohmann::json::array();
  std::set<std::string> hosts;
  for (const char* r : kRoles) {
    nlohmann::json j = {{"role", r}, {"external", lr.is_external(r)}};
    if (auto n = watch.node(r); n && n->trusted) {
      j["host"] = n->host;
      j["pid"] = n->pid;
      j["version"] = n->version;
      j["counters_since_start"] = counters_json(n->counters);
      hosts.insert(n->host);
    } else {
      j["host"] = nullptr;
    }
    if (r == names::kController && cs.steps_done > 0)
      j["counters_episode"] = counters_json(cs.controller_counters);
    nodes.push_back(std::move(j));
  }
  st_out.transport = {
      {"lane", lane},
      {"hosts", nlohmann::json(std::vector<std::string>(hosts.begin(), hosts.end()))},
      {"transports", transports_json(dds)},
      {"network", describe_network(dds)},
      {"attach_s", attach_s},
      {"ready_s", cs.ready_s},
      {"steps", cs.steps_done},
      {"step_time_us", st.blocks ? nlohmann::json{{"median", st.median_us},
                                                  {"p99", st.p99_us},
                                                  {"blocks", st.blocks},
                                                  {"what",
                                                   "per step, over blocks of 32 steps between the "
                                                   "controller's progress acks"}}
                                 : nlohmann::json(nullptr)},
      {"nodes", std::move(nodes)},
      {"ignored", ignored_json(ignored, watch.ignored())},
      {"malformed", malformed}};
}

// Resends climbing (loss, a slow peer): a warning once a second while they do.
class ResendWarning {
 public:
  explicit ResendWarning(std::string lane_s)
      : lane_s_(std::move(lane_s)), next_ns_(monotonic_ns() + 1'000'000'000) {}
  void check(LaneWatch& watch, std::int64_t now, std::ostream& progress) {
    if (now < next_ns_) return;
    next_ns_ = now + 1'000'000'000;
    std::uint64_t total = 0;
    std::string who;
    for (const char* r : kRoles)
      if (auto n = watch.node(r)) {
        total += n->counters.resends();
        if (n->counters.resends() > 0)
          who += (who.empty() ? "" : ", ") + std::string(r) + " " +
                 std::to_string(n->counters.resends());
      }
    if (known_ && total >= before_ + kResendWarnPerSecond)
      progress << "fjr: " << lane_s_ << ": warning: " << total - before_
               << " step messages re-sent in the last second (since start: " << who
               << "): packet loss or a slow peer\n"
               << std::flush;
    before_ = total;
    known_ = true;
  }

 private:
  std::string lane_s_;
  std::int64_t next_ns_;
  std::uint64_t before_ = 0;
  bool known_ = false;
};

// During the episode: an external node that announced it is stopping, or has been silent for
// loss_s, ends it (st peer_lost); "" while they are all there.
std::string external_lost(LaneWatch& watch, const std::vector<std::string>& external,
                          std::uint32_t lane, std::int64_t now, double loss_s, Status& st) {
  for (const auto& e : external) {
    const auto n = watch.node(e);
    if (!n) continue;
    st = Status::peer_lost;
    if (n->state == wire::LANE_STOPPING)
      return "external " + describe_node(*n, lane) +
             " announced that it is stopping during the episode";
    if (static_cast<double>(now - n->last_ns) * 1e-9 > loss_s)
      return "external " + describe_node(*n, lane) + " lost: no lane status for " + secs(loss_s) +
             " s";
  }
  return "";
}

// The external roles that are not in `attached`, "plant, controller".
std::string missing_of(const std::vector<std::string>& external,
                       const std::map<std::string, SeenNode>& attached) {
  std::string m;
  for (const auto& e : external)
    if (!attached.count(e)) m += (m.empty() ? "" : ", ") + e;
  return m;
}

// Ready: every external role announces itself (not stopping, heard within loss_s) before
// `until`; the client then claims them with the launcher's own nodes (LaneClient::run), and a
// node that serves another client is refused with that client named. Returns "" when every one
// did (in `attached`), else the reason and st: own_check's, or a timeout naming the missing.
std::string attach_external(LaneWatch& watch, const std::vector<std::string>& external,
                            std::uint32_t lane, const DdsOptions& dds, const DdsConfig& d,
                            std::chrono::steady_clock::time_point t0,
                            const std::function<std::string(Status&)>& own_check,
                            std::map<std::string, SeenNode>& attached, Status& st) {
  const double loss_s = timeouts_of(d).status_loss_s;
  const auto until = t0 + std::chrono::duration<double>(d.ready_timeout_s);
  for (;;) {
    attached.clear();
    for (const auto& e : external) {
      const auto n = watch.node(e);
      if (n && n->state != wire::LANE_STOPPING &&
          static_cast<double>(monotonic_ns() - n->last_ns) * 1e-9 < loss_s)
        attached[e] = *n;
    }
    st = Status::peer_lost;
    if (std::string why = own_check(st); !why.empty()) return why;
    if (attached.size() == external.size()) return "";
    if (std::chrono::steady_clock::now() > until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  st = Status::timeout;
  return "no external " + missing_of(external, attached) + " announced itself on lane " +
         std::to_string(lane) + " within dds.ready_timeout = " + secs(d.ready_timeout_s) +
         " s (is it running with --lane " + std::to_string(lane) + " --domain " +
         std::to_string(dds.domain_id) + " and reachable? " + describe_network(dds) + ")";
}

// Per node: the scheduling flags, the plant's FMU (plant: {fmu: ...}) and the controller's
// extras (test hooks, trace history).
std::function<std::vector<std::string>(const std::string&)> node_extras(
    const EpisodeSpec& ep, const PlantFmuSpec& fmu, const LaunchOptions& opt,
    const std::vector<std::uint32_t>& trace_members, int trace_every) {
  return [&ep, &fmu, &opt, trace_every, members = trace_members.size()](const std::string& role) {
    std::vector<std::string> a = scheduling_flags(ep.pacing, role == names::kPlant);
    if (role == names::kPlant) {
      const auto f = plant_fmu_flags(fmu);
      a.insert(a.end(), f.begin(), f.end());
    }
    if (role != names::kController) return a;
    a.insert(a.end(), opt.controller_args.begin(), opt.controller_args.end());
    // The trace writer keeps this episode's whole trace for a late recorder (bounded, as the
    // trace itself, by trace_max_bytes).
    if (trace_every > 0 && members > 0) {
      const std::int64_t chunks = trace_chunks_of(ep.steps, trace_every, members);
      if (chunks > kMinTraceHistoryChunks)
        a.insert(a.end(), {"--trace-history", std::to_string(chunks)});
    }
    return a;
  };
}

// The first failed member's reason, and the samples ignored from participants that are not
// the lane's nodes.
void report_episode(const EpisodeOutcome& out, const ClientIgnored& ig, std::uint64_t watched,
                    const std::string& lane_s, double elapsed_s, std::ostream& progress) {
  for (const auto& m : out.members)
    if (m.status != Status::ok && !m.reason.empty()) {
      progress << "fjr: " << lane_s << ": " << to_string(m.status) << ": " << m.reason << " (after "
               << elapsed_s << " s)\n"
               << std::flush;
      break;
    }
  if (ig.total() + watched > 0)
    progress << "fjr: " << lane_s
             << ": ignored samples from participants that are not the lane's nodes ("
             << ignored_text(ig, watched) << ")\n"
             << std::flush;
}

// The lane is the processes started here (and the external nodes that answer the claim): a
// claim answer or a status from any other process is ignored and counted.
void expect_children(LaneClient& client, LaneWatch& watch, const std::vector<Child>& children) {
  const std::string here = host_name();
  for (const auto& c : children) {
    const std::uint8_t role = wire_role_of(c.node);
    client.expect(role, LaneNodeId{here, c.pid});
    watch.expect(role, here, c.pid);
  }
}

// A stop signal (st timeout) or a child that exited (st peer_lost) ends the launch: the reason;
// "" otherwise.
std::string children_check(std::vector<Child>& children, std::uint32_t lane, Status& st) {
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
      return describe_exit_during_episode(c, lane);
    }
  return "";
}

ClientRunOptions client_options(const DdsConfig& d, const std::vector<std::uint32_t>& trace_members,
                                int trace_every, std::ostream& progress) {
  ClientRunOptions co;
  co.timeouts = timeouts_of(d);
  co.observers = d.observers;
  co.trace_members = trace_members;
  co.trace_every = trace_every;
  co.progress = &progress;
  return co;
}

// The ROS 2 mirror (dds.ros2_mirror, docs/ros2.md), or none. It is fed from the trace sink
// (mirrored): the rows of member 0 as the lane client hands them over, after the controller
// computed and sent them. It reads them and nothing else, so the lane's lock-step path and the
// run's bits are the same with it as without it. Its participant starts now, so that ROS 2
// tools discover it while the episode runs.
std::unique_ptr<ros2::Mirror> start_mirror(const Scenario& s, const DdsOptions& dds,
                                           std::ostream& progress) {
  if (!s.dds.ros2_mirror) return nullptr;
  ros2::MirrorOptions mo;
  mo.dds = dds;
  mo.dds.domain_id = ros2::domain_id(s.dds.ros2.domain);
  mo.dds.security.clear();
  mo.dds.security_role.clear();
  mo.dds.guid_prefix.clear();
  mo.ns = s.dds.ros2.ns;
  mo.h_ns = s.episode.h_ns;
  mo.subscribers = s.dds.ros2.subscribers;
  mo.wait_s = s.dds.ready_timeout_s;
  auto mirror = std::make_unique<ros2::Mirror>(mo);
  progress << "fjr: ROS 2 mirror: " << mirror->describe() << "\n";
  return mirror;
}

TraceSink mirrored(const TraceSink& sink, ros2::Mirror* mirror) {
  if (!mirror) return sink;
  return [sink, mirror](std::uint32_t m, const TraceRow& r) {
    if (sink) sink(m, r);
    if (m == 0) mirror->publish(r);
  };
}

// What the ROS 2 mirror published, one line.
void report_mirror(const ros2::MirrorStats& ms, std::ostream& progress) {
  progress << "fjr: ROS 2 mirror: " << ms.rows << " steps published to " << ms.subscribers
           << " subscriber(s)"
           << (ms.waited_out ? " (fewer than dds.ros2.subscribers within dds.ready_timeout)" : "")
           << (ms.ack_timeouts ? ", " + std::to_string(ms.ack_timeouts) +
                                     " acknowledgment wait(s) of 1 s ran out"
                               : std::string())
           << (ms.subscribers > 0 && !ms.last_acknowledged
                   ? " (the last rows are not acknowledged: a subscriber left?)"
                   : "")
           << "\n"
           << std::flush;
}

// Every node's counters after the episode: waits (up to 0.6 s) for one more status
// announcement of each live node (they come every 0.25 s); a node silent for a second already
// (stopped, hung) is not waited for.
void wait_last_status(LaneWatch& watch) {
  std::map<std::string, std::uint64_t> heard_before;
  for (const char* r : kRoles)
    if (auto n = watch.node(r)) heard_before[r] = n->heard;
  const auto cdead = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
  for (;;) {
    bool all = true;
    for (const char* r : kRoles) {
      auto n = watch.node(r);
      if (n && n->state != wire::LANE_STOPPING && n->heard <= heard_before[r] &&
          monotonic_ns() - n->last_ns < 1'000'000'000)
        all = false;
    }
    if (all || std::chrono::steady_clock::now() > cdead) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// What every start of one lane shares (run_distributed may start a secured lane again).
struct LaneRun {
  const Scenario& s;
  const DdsOptions& dds;
  const LaneRoles& lr;
  const TraceSink& sink;
  const std::vector<std::uint32_t>& trace_members;
  int trace_every;
  std::ostream& progress;
  const LaunchOptions& opt;
  LaunchStats* stats;
  ros2::Mirror* mirror;
  std::chrono::steady_clock::time_point t0;
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// Starts of a lane: a secured lane of the launcher's own nodes whose claim or ready barrier
// timed out is started again, twice at most (docs/security.md, "A stalled handshake").
int lane_starts(const DdsOptions& dds, const LaneRoles& lr) {
  return !dds.security.empty() && lr.external.empty() ? 3 : 1;
}

// One start of the lane: its participant, its node processes, the claim and the episode.
// *stalled: the claim or the ready barrier timed out and the lane may be started again
// (`may_retry`); nothing of the episode ran then.
EpisodeOutcome run_lane_once(const LaneRun& r, bool may_retry, bool& stalled) {
  const Scenario& s = r.s;
  const DdsOptions& dds = r.dds;
  const LaneRoles& lr = r.lr;
  const LaunchOptions& opt = r.opt;
  std::ostream& progress = r.progress;
  const std::vector<std::string>& external = lr.external;
  stalled = false;
  // The run's own partitions (scope) and the nodes' owner: this launcher's participant, whose
  // GUID Fast DDS fixes before it is enabled (docs/wire.md, "Who a lane obeys"). With an
  // external node the lane uses the unscoped partitions, where a node started by hand lives;
  // the claim then keeps other clients off it.
  // So does a run with foreign recorders (dds.observers): they subscribe to fjr.lane.<lane>.
  const std::string scope =
      external.empty() && s.dds.observers == 0 ? random_scope() : std::string();
  Participant p(dds, "fjr-launcher-lane" + std::to_string(opt.lane), true);
  // With DDS-Security the plugins adjust the GUID prefix when the participant is enabled, so
  // the nodes are not told an owner: they are free-standing in the run's scope and the client
  // claims them (authentication already keeps other participants out).
  const std::vector<std::string> args =
      lane_node_args(opt.lane, scope, dds.security.empty() ? p.prefix_hex() : "",
                     node_flags(dds, opt.verbose_nodes));

  std::vector<Child> children;
  pid_t pgid = 0;
  EpisodeOutcome out;
  const std::string lane_s = "lane " + std::to_string(opt.lane);
  try {
    const auto extra = node_extras(s.episode, s.plant_fmu, opt, r.trace_members, r.trace_every);
    const std::string what = spawn_lane(
        lr, opt.lane, args, extra,
        [&](const Child& c) {
          if (opt.on_spawn) opt.on_spawn(c.node, c.pid);
        },
        pgid, children);
    progress << lane_started_text(opt.lane, dds, what, external) << "; partitions "
             << lane_partition(opt.lane, scope) << ", " << status_partition(scope) << "\n";
    if (dds.network.any() || !external.empty())
      progress << "fjr: DDS: " << describe_network(dds) << "\n";
    {
      LaneClient client(p, opt.lane, scope);
      LaneWatch watch(p, opt.lane, scope);
      watch.track_nonce(client.nonce());
      expect_children(client, watch, children);
      client.on_claimed([&watch](const std::vector<LanePeer>& peers) { watch.pin(peers); });
      p.enable();
      ClientRunOptions co = client_options(s.dds, r.trace_members, r.trace_every, progress);
      // The launcher notices a silent external node a little before the lane client does
      // (status_loss_s), so that the reason names its host.
      const double external_loss_s = co.timeouts.status_loss_s - 0.1;
      std::map<std::string, SeenNode> attached;
      const std::function<std::string(Status&)> own_check = [&](Status& st) {
        return children_check(children, opt.lane, st);
      };
      Status st = Status::peer_lost;
      if (std::string why = attach_external(watch, lr.external, opt.lane, dds, s.dds, r.t0,
                                            own_check, attached, st);
          !why.empty())
        out = failed_outcome(s.episode.members.size(), st, why);
      for (const auto& [role, n] : attached)
        progress << "fjr: " << lane_s << ": using external " << describe_node(n, opt.lane)
                 << ", fjr " << n.version << "\n";
      ResendWarning resend_warning(lane_s);
      co.check = [&](Status& st) -> std::string {
        if (std::string r = own_check(st); !r.empty()) return r;
        const std::int64_t now = monotonic_ns();
        resend_warning.check(watch, now, progress);
        return external_lost(watch, lr.external, opt.lane, now, external_loss_s, st);
      };
      ClientRunStats cs;
      const double attach_s = r.elapsed();
      if (out.members.empty()) {
        out = client.run(s.episode, r.sink, co, &cs);
        stalled = may_retry && cs.timed_out_before_start && !stop_requested();
        if (r.mirror && !stalled) report_mirror(r.mirror->finish(), progress);
        report_episode(out, client.ignored(), watch.ignored(), lane_s, r.elapsed(), progress);
        // Observers (dds.observers) get a second to complete their reliable record (trace
        // chunks still being repaired) before the nodes and their writers go away.
        if (s.dds.observers > 0 && !stop_requested())
          std::this_thread::sleep_for(std::chrono::seconds(1));
      }
      wait_last_status(watch);
      // External nodes are never stopped: they are released for the next client, and the
      // launcher's own nodes are stopped by their pids below.
      if (external.empty())
        client.shutdown_lane();
      else
        client.release();
      if (r.stats)
        fill_stats(*r.stats, cs, watch, client.ignored(), lr, dds, opt.lane, attach_s,
                   p.malformed()->count());
      // Own children exit on the shutdown; give them a moment while our participant still lives
      // (so the shutdown sample is delivered), then the participant goes.
      if (external.empty()) wait_all(children, 2.0);
    }
    p.close();
    stop_children(children, pgid, 0.0);
  } catch (...) {
    stop_children(children, pgid, 0.0);
    throw;
  }
  return out;
}

}  // namespace

EpisodeOutcome run_distributed(const Scenario& s, const TraceSink& sink,
                               const std::vector<std::uint32_t>& trace_members, int trace_every,
                               std::ostream& progress, const LaunchOptions& opt,
                               LaunchStats* stats) {
  // Bad input first, before any process starts (exit code 2 for the caller).
  const DdsOptions dds = dds_options_of(s);
  check_lane_security(dds, names::kLauncher);
  clean_stale_shm();  // leftovers of killed processes never break this run

  std::unique_ptr<ros2::Mirror> mirror = start_mirror(s, dds, progress);
  const TraceSink run_sink = mirrored(sink, mirror.get());
  const LaneRoles lr = lane_roles(s, opt.node_dir);
  const std::string lane_s = "lane " + std::to_string(opt.lane);

  SignalScope signals;
  const LaneRun run{s,
                    dds,
                    lr,
                    run_sink,
                    trace_members,
                    trace_every,
                    progress,
                    opt,
                    stats,
                    mirror.get(),
                    std::chrono::steady_clock::now()};
  const int starts = lane_starts(dds, lr);
  EpisodeOutcome out;
  for (int k = 1;; ++k) {
    bool stalled = false;
    out = run_lane_once(run, k < starts, stalled);
    if (stats) {
      stats->starts = k;
      if (stats->transport.is_object()) stats->transport["starts"] = k;
    }
    if (!stalled) break;
    progress << "fjr: " << lane_s << ": " << out.members.at(0).reason
             << "; a secured handshake can stall in Fast DDS 2.9, so the lane's nodes start "
                "again (start "
             << k + 1 << " of " << starts << ")\n";
  }
  out.wall_s = run.elapsed();
  progress << "fjr: " << lane_s << " done in " << out.wall_s << " s"
           << (lr.external.empty() ? "" : " (external nodes left running)") << "\n";
  return out;
}

}  // namespace fjr
