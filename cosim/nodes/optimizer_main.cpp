// fjr-optimizer: the optimiser node. Discovers the live lanes of a DDS domain from their status
// announcements, runs the `fjr optimize` job (GainOptimizer over a DistributedEvaluator) and
// writes the same outputs as `fjr optimize --in-process`. `fjr optimize` starts it with the
// lanes; it can also be started by hand against lanes started elsewhere.
//
//   fjr-optimizer --scenario FILE --out DIR [--origin PATH] [--resume] [--domain D] [--lanes N]
//                 [--discovery-timeout S] [--security DIR] [--no-plot] [--keep-lanes] [--split]
//                 [--max-members N] [--scope ID] [--guid-prefix HEX]
//
// `fjr optimize` passes the resolved scenario as DIR/optimizer-scenario.yaml and the user's file as
// --origin.
//
// Exit codes: 0 ok, 2 bad input, 3 a failed run (no live lane, interrupted), 4 diverged.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "fjr/cosim/children.hpp"
#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/distributed_evaluator.hpp"
#include "fjr/cosim/node_cli.hpp"
#include "fjr/cosim/timeouts.hpp"
#include "fjr/optimizer/optimize_job.hpp"
#include "fjr/runtime/scenario.hpp"

using namespace fjr;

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
  add_scope_flag(app, scope);
  app.add_option("--guid-prefix", guid_prefix,
                 "this participant's GUID prefix (24 hex digits; set by fjr optimize, whose "
                 "lanes obey only it)")
      ->check(guid_prefix_validator());
  if (const int code = parse_command_line(app, argc, argv, "fjr-optimizer"); code >= 0) return code;
  try {
    Scenario s = load_scenario(scenario);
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
    eo.discovery_timeout_s = discovery_timeout ? *discovery_timeout : eo.timeouts.discovery_s();
    eo.log = &std::cerr;
    eo.split_ensembles = split;
    eo.scope = scope;
    eo.max_members_per_episode = max_members;
    for (int l = 0; l < s.dds.lanes; ++l) eo.prepare_lanes.push_back(static_cast<std::uint32_t>(l));

    OptimizeJob job;
    job.dir = out;
    job.resume = resume;
    job.plots = !no_plot;
    job.progress_tty = isatty(STDERR_FILENO) != 0;  // stderr is the launcher's

    int code = 3;
    {
      DistributedEvaluator ev(dds, eo);
      try {
        ev.discover();
        code = run_optimize_job(s, ev, job, std::cerr);
        std::cerr << "fjr-optimizer: " << ev.episodes_run() << " episode run(s) on lanes, "
                  << ev.reruns() << " re-run(s) after a lane failure; " << ev.timing_text() << "\n";
      } catch (...) {
        keep_lanes ? ev.release_lanes() : ev.shutdown_lanes(0.5);
        throw;
      }
      keep_lanes ? ev.release_lanes() : ev.shutdown_lanes(1.0);
    }  // the participant goes here (no /dev/shm leftovers)
    if (stop_requested() && code == 0) code = 3;
    return code;
  } catch (const InputError& e) {
    std::cerr << "fjr-optimizer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fjr-optimizer: error: " << e.what() << "\n";
    return 3;
  }
}
