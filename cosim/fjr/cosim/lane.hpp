#pragma once
// The lock-step lane protocol (ARCHITECTURE.md, "One step of the distributed loop"):
//
//   client --EpisodeSpec--> every node, re-sent until each of plant, reference and controller
//          has answered Ack(ready) (the ready barrier, with a timeout)
//   client --Control(start)--> lane
//   reference --ReferenceSample(chunks of 32 steps)--> controller, up to 4 chunks ahead of the
//          controller's Ack(progress) (every 32 steps): off the critical path
//   plant --PlantState(k)--> controller --ControlCommand(k)--> plant --PlantState(k+1)--> ...
//   controller --TraceChunk, EpisodeResult--> client
//
// One DDS round trip per step; both sides answer inside their reader callbacks. The per-step
// topics are best effort: the controller sends ControlCommand(k) again when PlantState(k+1)
// is late, the plant answers a repeated command with its cached PlantState(k+1) and sends
// PlantState(k) again when no command comes. Every message carries lane, run nonce, episode
// and step; anything else is ignored and counted. Each lane has its own partition.
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/controller/controller_role.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/cosim/dds.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

enum class NodeRole { plant, reference, controller };
const char* to_string(NodeRole r);

struct NodeOptions {
  DdsOptions dds;
  std::uint32_t lane = 0;
  bool verbose = false;
};

// The node programs' main loops: serve episode after episode on one participant until
// Control(shutdown) for the lane, SIGINT or SIGTERM. Return the process exit code.
int run_node(NodeRole role, const NodeOptions& opt);

// Parses the common node flags (--lane, --domain, --profile, --transport, --no-data-sharing,
// --reliable-loop, --verbose) and runs the node; bad flags: message and exit code 2.
int node_main(NodeRole role, int argc, char** argv);

struct ClientRunOptions {
  double ready_timeout_s = 10.0;
  double step_timeout_s = 3.0;  // no progress for this long: the episode fails
  double status_loss_s = 2.5;   // a node silent on the status topic this long is lost
  std::vector<std::uint32_t> trace_members;
  int trace_every = 1;  // 0: no trace
  // Called every few ms while waiting; a non-empty string aborts the episode with it as the
  // reason (and `abort_status` as the status), e.g. a dead child process.
  std::function<std::string(Status& abort_status)> check;
  std::ostream* progress = nullptr;
};

struct ClientRunStats {
  double ready_s = 0;      // spec to all ready
  double loop_wall_s = 0;  // controller: first state to result
  std::int64_t steps_done = 0;
  std::uint64_t trace_rows = 0;
  wire::CounterSet controller_counters;
};

// The client side of one lane: owns its endpoints on a participant; runs episodes one after
// the other. The run nonce is random per LaneClient.
class LaneClient {
 public:
  LaneClient(Participant& p, std::uint32_t lane);
  ~LaneClient();
  EpisodeOutcome run(const EpisodeSpec& spec, const TraceSink& sink, const ClientRunOptions& o,
                     ClientRunStats* stats = nullptr);
  // Asks the lane's nodes to exit.
  void shutdown_lane();
  std::uint64_t nonce() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fjr
