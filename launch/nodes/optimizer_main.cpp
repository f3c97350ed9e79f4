// fjr-optimizer: the optimiser node. Discovers the live lanes of a DDS domain from their status
// announcements, runs the `fjr optimize` job (GainOptimizer over a DistributedEvaluator) and
// writes the same outputs as `fjr optimize --in-process`. `fjr optimize` starts it with the
// lanes; it can also be started by hand against lanes started elsewhere.
//
//   fjr-optimizer --scenario FILE --out DIR [--origin PATH] [--resume] [--domain D] [--lanes N]
//                 [--discovery-timeout S] [--security DIR] [--no-plot] [--keep-lanes] [--split]
//                 [--max-members N] [--scope ID] [--guid-prefix HEX]
//                 [--lane-node LANE:ROLE:PID ...]
//
// `fjr optimize` passes the resolved scenario as DIR/optimizer-scenario.yaml and the user's file as
// --origin, and names every node it started (--lane-node 0:plant:1234, on this host): the lane's
// status and claim answers count only from those processes. Only lanes 0 .. N-1 (--lanes)
// count; anything else is ignored and counted (the last log line, summary.json's
// optimizer.ignored).
//
// Exit codes: the table of fjr/core/exit_codes.hpp (docs/outputs.md): 0 ok, 1 internal error,
// 2 bad input, 3 no live lane left, 4 diverged, 5 deadline missed, 6 rejected, 128 + the signal
// when a stop signal ended it.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "fjr/config/overrides.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/node_cli.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/distributed_evaluator.hpp"
#include "fjr/optimizer/optimize_job.hpp"

using namespace fjr;

namespace {

// "LANE:ROLE:PID" (0:plant:1234) -> lane, wire role, pid; nullopt when it is not one.
struct LaneNode {
  std::uint32_t lane = 0;
  std::uint8_t role = 0;
  std::int32_t pid = 0;
};
std::optional<LaneNode> parse_lane_node(const std::string& t) {
  const auto a = t.find(':'), b = t.rfind(':');
  if (a == std::string::npos || a == b) return std::nullopt;
  LaneNode n;
  const std::string lane = t.substr(0, a), role = t.substr(a + 1, b - a - 1), pid = t.substr(b + 1);
  auto num = [](const std::string& s, auto& v) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && ec == std::errc() && end == s.data() + s.size();
  };
  if (!num(lane, n.lane) || n.lane >= 64 || !num(pid, n.pid) || n.pid <= 0) return std::nullopt;
  for (std::uint8_t r : topics::kNodeRoles)
    if (role == role_name(r)) n.role = r;
  if (n.role == 0) return std::nullopt;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  install_stop_handlers();
  std::string scenario, out, origin, security;
  bool resume = false, no_plot = false, keep_lanes = false, split = false;
  std::optional<int> domain, lanes;
  std::optional<double> discovery_timeout;
  int max_members = 0;
  CLI::App app{"fjr-optimizer: the optimiser node of `fjr optimize`", "fjr-optimizer"};
  app.add_option("--scenario", scenario, "scenario YAML (e.g. the resolved scenario of a run)")
      ->required();
  app.add_option("--origin", origin, "the file the scenario was resolved from (named in outputs)");
  app.add_option("--out", out, "output directory (history.csv, summary.json, ...)")->required();
  app.add_flag("--resume", resume, "continue the interrupted run in DIR through its history");
  app.add_option("--domain", domain, "DDS domain id (default: the scenario's dds.domain)")
      ->check(CLI::Range(0, 232));
  app.add_option("--lanes", lanes, "lanes to wait for (default: the scenario's dds.lanes)")
      ->check(CLI::Range(1, 64));
  app.add_option("--discovery-timeout", discovery_timeout,
                 "wait at most S s for the lanes, then go on with the live ones")
      ->check(CLI::Range(1e-3, 3600.0));
  app.add_option("--security", security,
                 "DDS-Security DIR of `fjr security init` (default: the scenario's dds.security)");
  app.add_flag("--no-plot", no_plot, "do not write PNG plots");
  app.add_flag("--keep-lanes", keep_lanes,
               "release the lanes at the end instead of asking them to shut down");
  app.add_flag("--split", split,
               "spread one ensemble's members over several idle lanes (slower on 2 cores)");
  app.add_option("--max-members", max_members,
                 "at most N members per episode (0: no limit; 1: B = 1, for benchmarks)")
      ->check(CLI::Range(0, 64));
  std::string scope, guid_prefix;
  std::vector<std::string> lane_nodes;
  add_scope_flag(app, scope);
  app.add_option("--lane-node", lane_nodes,
                 "LANE:ROLE:PID of a node started for the optimiser on this host (repeatable; set "
                 "by fjr optimize): only that process counts for that lane and role")
      ->check([](const std::string& t) {
        return parse_lane_node(t) ? std::string()
                                  : "expected LANE:ROLE:PID (0:plant:1234), got '" + t + "'";
      })
      ->group("");  // set by fjr optimize: not in --help
  app.add_option("--guid-prefix", guid_prefix,
                 "this participant's GUID prefix (24 hex digits; set by fjr optimize, whose "
                 "lanes obey only it)")
      ->check(guid_prefix_validator())
      ->group("");
  if (const int code = parse_command_line(app, argc, argv, "fjr-optimizer"); code >= 0) return code;
  bool discovering = false, discovered = false;
  try {
    Scenario s = load_scenario(scenario);
    refuse_realtime_pacing(s);
    // The file the scenario came from (its resolved copy names it: --resume compares them).
    if (!origin.empty()) s.path = origin;
    Overrides o;
    o.domain_id = domain;
    o.lanes = lanes;
    if (domain || lanes) apply_overrides(s, o);
    if (!security.empty()) s.dds.security = std::filesystem::absolute(security).string();
    DdsOptions dds = dds_options_of(s);
    dds.guid_prefix = guid_prefix;

    DistributedEvaluatorOptions eo;
    eo.expected_lanes = s.dds.lanes;
    eo.timeouts = timeouts_of(s.dds);
    // Test hook (CONTRIBUTING.md, "Test hooks"): a longer claim window, so that a fake node that
    // matches the optimiser only after Fast DDS's 3 s re-announcement still answers the claim.
    if (const char* settle = std::getenv("FJR_TEST_CLAIM_SETTLE_S"))
      eo.timeouts.claim_settle_s = std::clamp(std::atof(settle), 0.0, 30.0);
    eo.discovery_timeout_s = discovery_timeout ? *discovery_timeout : eo.timeouts.discovery_s();
    eo.log = &std::cerr;
    eo.split_ensembles = split;
    eo.scope = scope;
    eo.max_members_per_episode = max_members;
    for (int l = 0; l < s.dds.lanes; ++l) eo.prepare_lanes.push_back(static_cast<std::uint32_t>(l));
    const std::string here = host_name();
    for (const auto& t : lane_nodes) {
      const LaneNode n = *parse_lane_node(t);
      eo.expected_nodes[n.lane][n.role] = LaneNodeId{here, n.pid};
    }

    OptimizeJob job;
    job.dir = out;
    job.resume = resume;
    job.plots = !no_plot;
    job.progress_tty = isatty(STDERR_FILENO) != 0;  // stderr is the launcher's

    int code = exit_code::internal_error;
    {
      DistributedEvaluator ev(dds, eo);
      discovering = true;
      try {
        ev.discover();  // no live lane: a DdsError, the run's lost peers
        discovered = true;
        code = run_optimize_job(s, ev, job, std::cerr);
        std::cerr << "fjr-optimizer: " << ev.episodes_run() << " episode run(s) on lanes, "
                  << ev.reruns() << " re-run(s) after a lane failure; " << ev.timing_text() << "\n"
                  << "fjr-optimizer: " << ev.ignored_text() << "\n";
      } catch (...) {
        keep_lanes ? ev.release_lanes() : ev.shutdown_lanes(0.5);
        throw;
      }
      keep_lanes ? ev.release_lanes() : ev.shutdown_lanes(1.0);
    }  // the participant goes here (no /dev/shm leftovers)
    if (stop_requested()) code = exit_code::interrupted_by(stop_signal());
    return code;
  } catch (const InputError& e) {
    std::cerr << "fjr-optimizer: " << e.what() << "\n";
    return exit_code::usage;
  } catch (const DdsError& e) {
    // Before discovery, DDS settings that Fast DDS refused (as in the node programs); during
    // it, no live lane; later, a failure of ours.
    std::cerr << "fjr-optimizer: " << e.what() << "\n";
    if (stop_requested()) return exit_code::interrupted_by(stop_signal());
    if (!discovering) return exit_code::usage;
    return discovered ? exit_code::internal_error : exit_code::peer_lost;
  } catch (const std::exception& e) {
    std::cerr << "fjr-optimizer: internal error: " << e.what() << "\n";
    return stop_requested() ? exit_code::interrupted_by(stop_signal()) : exit_code::internal_error;
  }
}
