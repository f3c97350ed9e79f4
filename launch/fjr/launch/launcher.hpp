#pragma once
// The distributed run on this machine: starts fjr-plant, fjr-reference and fjr-controller as
// child processes (one lane), runs the episode over DDS through a LaneClient, collects the
// result and the trace (over the trace topic), and stops the children.
//
// External roles (dds.external, `--external plant`): not started; the launcher waits up to
// dds.ready_timeout for them to announce themselves on the lane status topic, names their host
// and pid, ends the episode as peer_lost when one announces it is stopping or is silent for
// status_loss_s, and never stops them (no Control(shutdown): only its own children get
// SIGTERM).
//
// No child outlives the launcher: each child gets PR_SET_PDEATHSIG (SIGTERM) and the three
// share a process group that the launcher kills at the end; SIGINT/SIGTERM during the run stop
// everything (the outcome's members then say "interrupted"). A dead child or a timeout gives
// members with Status::peer_lost / Status::timeout and a reason that names the node.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

struct LaunchOptions {
  std::uint32_t lane = 0;
  std::string node_dir;  // where fjr-plant & co. are; empty: search (see find_node)
  bool verbose_nodes = false;
  // Called (on the launcher's thread) after each node process is started.
  std::function<void(const std::string& node, int pid)> on_spawn;
  std::vector<std::string> controller_args;  // extra flags for fjr-controller (test hooks)
};

struct LaunchStats {
  double ready_s = 0;
  double loop_wall_s = 0;  // controller: PlantState(0) to the result
  std::int64_t steps_done = 0;
  // Controller: median / p99 of one lock-step step, per step (ClientRunStats).
  std::int64_t step_median_ns = 0, step_p99_ns = 0;
  std::uint64_t trace_rows = 0;
  std::uint64_t controller_resends = 0, controller_stale = 0, controller_duplicates = 0;
  // The lane's `transport` entry of summary.json: hosts, transports, ready time, step time
  // median / p99, every node's counters (docs/outputs.md, "summary.json").
  nlohmann::json transport;
  // How often the lane was started: a secured lane whose handshake stalled starts again
  // (docs/security.md, "A stalled handshake").
  int starts = 1;
};

// Throws InputError for a bad dds.transport or dds.profile (exit code 2), std::runtime_error
// when the node programs cannot be found.
EpisodeOutcome run_distributed(const Scenario& s, const TraceSink& sink,
                               const std::vector<std::uint32_t>& trace_members, int trace_every,
                               std::ostream& progress, const LaunchOptions& opt = {},
                               LaunchStats* stats = nullptr);

// Path of a node program: $FJR_NODE_DIR, then the directory of the running executable
// (/proc/self/exe), then the build tree's node directory; throws std::runtime_error.
std::string find_node(const std::string& name, const std::string& hint_dir = "");

}  // namespace fjr
