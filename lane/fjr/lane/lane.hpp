#pragma once
// The lock-step lane protocol (docs/architecture.md, "One step of the lock-step loop"):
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
//
// Code: node.hpp (the protocol every node shares), plant_node.cpp, reference_node.cpp,
// controller_node.cpp (one adapter per role), lane_client.hpp (the client), and the DDS-free
// pieces resend_backoff.hpp, reference_window.hpp, trace_chunker.hpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "fjr/core/plant_fmu.hpp"
#include "fjr/core/scheduling.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane_client.hpp"

namespace fjr {

enum class NodeRole { plant, reference, controller };
const char* to_string(NodeRole r);

// The trace writer's history when no larger one is asked for: 64 chunks of 256 rows (16,384
// steps of one traced member).
inline constexpr int kMinTraceHistoryChunks = 64;

struct NodeOptions {
  DdsOptions dds;
  std::uint32_t lane = 0;
  bool verbose = false;
  // Test hook (fjr-controller --test-delay-steps K1,K2 --test-delay-us D): the controller
  // waits D us before it sends ControlCommand(k) for each listed k.
  std::vector<std::int64_t> test_delay_steps;
  std::int64_t test_delay_us = 0;
  std::string scope;  // run scope (partitions fjr.lane.<lane>.<scope>, fjr.status.<scope>)
  std::string owner;  // GUID prefix (hex) of the only client obeyed; empty: free-standing
  // Controller: TraceChunks its transient-local trace writer keeps for a late recorder
  // (--trace-history N; at least kMinTraceHistoryChunks). fjr run passes the episode's count.
  int trace_history_chunks = kMinTraceHistoryChunks;
  // Real time (--sched-policy, --sched-priority, --sched-cpu, --lock-memory, --spin-us; fjr run
  // passes pacing.scheduling and pacing.spin_us): the plant's paced thread and the receive
  // threads that deliver ControlCommand (plant) and PlantState (controller).
  SchedulingSpec scheduling;
  std::int64_t spin_ns = 0;
  // Plant: a co-simulation FMU instead of eq. (1) (--plant-fmu; fjr run passes the scenario's
  // plant: {fmu: ...}; docs/fmi.md).
  PlantFmuSpec plant_fmu;
};

// The fjr-plant flags that carry `f` (none for the built-in plant): --plant-fmu PATH
// --plant-fmu-input NAME --plant-fmu-outputs N1,N2,N3,N4.
std::vector<std::string> plant_fmu_flags(const PlantFmuSpec& f);

// The node programs' main loops: serve episode after episode on one participant until
// Control(shutdown) for the lane (exit code 0), SIGINT, SIGTERM or SIGHUP (128 + the signal).
int run_node(NodeRole role, const NodeOptions& opt);

// The node programs' command line (node_cli.cpp):
//   --lane N                 the lane (default 0)
//   --domain D               DDS domain id (default 42)
//   --profile FILE[#NAME]    Fast DDS XML profile instead of the built-in loopback one
//   --transport T            shm+udp | udp | shm (built-in profile)
//   --data-sharing | --no-data-sharing
//   --reliable-loop          per-step topics reliable instead of best effort with resends
//   --drop-data-percent P    fault injection: the lossy UDP test transport dropping P % of DATA
//   --verbose                log episodes and matching on stderr
//   --test-delay-steps K1,K2 --test-delay-us D   (controller) test hook: reply D us late at Ki
//   --trace-history N        (controller) trace chunks kept for a late recorder (default 64)
//   --scope ID               run scope: the partitions of one launcher's run (set by launchers)
//   --owner GUIDPREFIX       obey only this participant (24 hex digits; set by launchers);
//                            without it the node is free-standing and serves whoever claims it
//   --sched-policy other|fifo|rr --sched-priority N --sched-cpu C1,C2 --lock-memory
//   --spin-us S              real time: scheduling of the paced threads (docs/realtime.md)
//   --plant-fmu FILE.fmu --plant-fmu-input U --plant-fmu-outputs X1,X2,X3,X4
//                            (plant) a co-simulation FMU is the plant (docs/fmi.md)
// then runs the node; bad flags: one line on stderr and exit code 2.
int node_main(NodeRole role, int argc, char** argv);

}  // namespace fjr
