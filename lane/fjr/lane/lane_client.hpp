#pragma once
// The client side of one lane (the launchers, fjr-optimizer, the tests): sends EpisodeSpec
// until the ready barrier is passed, starts the episode, watches progress and the nodes'
// status announcements, and collects EpisodeResult and the trace chunks (protocol: lane.hpp).
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/core/spec.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

struct ClientRunOptions {
  Timeouts timeouts;  // ready_s, step_s (sent to the nodes in the spec), status_loss_s, ...
  std::vector<std::uint32_t> trace_members;
  int trace_every = 1;  // 0: no trace
  // Foreign recorders to wait for at the ready barrier: Ack(ready) from this many distinct
  // writers with the role ROLE_OBSERVER (dds.observers; docs/wire.md).
  int observers = 0;
  // Called every few ms while waiting; a non-empty string aborts the episode with it as the
  // reason (and `abort_status` as the status), e.g. a dead child process.
  std::function<std::string(Status& abort_status)> check;
  std::ostream* progress = nullptr;
};

// A node of the lane as its claim answered: role, where it runs, its participant.
struct LanePeer {
  std::uint8_t role = 0;  // wire::ROLE_PLANT, ROLE_REFERENCE, ROLE_CONTROLLER
  std::string role_name;  // "plant", ...
  std::string host;
  std::int32_t pid = 0;
  std::string guid_prefix;  // 24 hex digits
};

// A node as the process that runs it: its host name and pid (LaneStatus.host and .pid, the
// "host=H;pid=P" of its Ack(claimed)).
struct LaneNodeId {
  std::string host;
  std::int32_t pid = 0;
};

// Samples the client ignored, never applied, because their writer is not the lane's: an answer
// to its claim from a participant that is not the expected node (another host or pid), an ack,
// result, trace chunk or status of its lane from a writer that is not the pinned node, and a
// header naming another role than the topic's (docs/wire.md, "Who a lane obeys").
struct ClientIgnored {
  std::uint64_t claim_answers = 0, acks = 0, results = 0, trace = 0, status = 0, wrong_role = 0;
  std::string first_writer;  // GUID of the first writer ignored, "" if none
  std::uint64_t total() const {
    return claim_answers + acks + results + trace + status + wrong_role;
  }
};

// What the client sent of the messages it repeats until they are answered (ResendPacer: the
// first at once, then at most one every Timeouts::spec_resend_s).
struct ClientSent {
  std::uint64_t claims = 0;  // Control(claim)
  std::uint64_t specs = 0;   // EpisodeSpec, the first of each episode and every re-send
};

struct ClaimResult {
  // ok; rejected: a node is owned by another client (error names the owner: nonce, host, pid)
  // or two nodes of one role answered (both named); timeout: a role did not answer.
  Status status = Status::ok;
  std::string error;
  std::vector<LanePeer> peers;  // plant, reference, controller
  bool ok() const { return status == Status::ok; }
};

// What one episode showed of each node (the counters are the node's, since it started).
struct NodeReport {
  LanePeer peer;
  double ready_s = -1;  // from the first EpisodeSpec to its Ack(ready); -1: not ready
  wire::CounterSet counters{};
  std::uint64_t forged = 0;  // forged samples the node refused
};
struct NodeReports {
  std::vector<NodeReport> nodes;    // plant, reference, controller
  std::uint64_t client_forged = 0;  // samples of the episode from other writers, ignored
};

struct ClientRunStats {
  double ready_s = 0;      // spec to all ready
  double loop_wall_s = 0;  // controller: first state to result
  std::int64_t steps_done = 0;
  // Controller: median / p99 of one lock-step step (EpisodeResult.step_median_ns, _p99_ns).
  std::int64_t step_median_ns = 0, step_p99_ns = 0;
  std::uint64_t trace_rows = 0;
  wire::CounterSet controller_counters;  // the controller's, for this episode
  NodeReports nodes;                     // filled when the episode ran to its result
  // The claim or the ready barrier timed out: nothing of the episode ran (docs/security.md,
  // "A stalled handshake").
  bool timed_out_before_start = false;
};

// Owns its endpoints on a participant; runs episodes one after the other. The run nonce is
// random per LaneClient. `scope` picks the partitions (lane_partition): the launcher's run
// scope, or "" for nodes started without one.
//
// Ownership: before its first episode the client claims the lane's nodes (claim(), also done
// by run()): every role must answer, none may be owned by another client, and no role may
// answer from two participants. A role whose process is known (expect(): the nodes a launcher
// started) counts only the answer of that host and pid; any other answer is ignored and
// counted. The claimed participants are pinned for every episode: Control(start) names them,
// and the client takes acks, results, trace chunks and status of its lane only from them;
// samples from any other writer are ignored and counted (ignored()), never applied.
class LaneClient {
 public:
  LaneClient(Participant& p, std::uint32_t lane, const std::string& scope = "");
  ~LaneClient();
  // Claims the nodes (waits up to t.ready_s; `check` as in ClientRunOptions). Idempotent once
  // claimed. A failed claim releases whatever it got.
  ClaimResult claim(const Timeouts& t = {}, const std::function<std::string(Status&)>& check = {});
  // Only the process `id` may be the lane's `role` node (wire::ROLE_PLANT, ...): the launchers
  // name the nodes they started. Set before the claim.
  void expect(std::uint8_t role, const LaneNodeId& id);
  // Called with the pinned peers when a claim succeeds (under the client's lock: it must not
  // call the client).
  void on_claimed(std::function<void(const std::vector<LanePeer>&)> f);
  // Frees the claimed nodes for other clients (they keep running).
  void release();
  bool claimed() const;
  std::vector<LanePeer> peers() const;  // the claimed nodes
  const std::string& scope() const;
  EpisodeOutcome run(const EpisodeSpec& spec, const TraceSink& sink, const ClientRunOptions& o,
                     ClientRunStats* stats = nullptr);
  // Asks the lane's nodes to exit.
  void shutdown_lane();
  std::uint64_t nonce() const;
  // Since the client was made.
  ClientIgnored ignored() const;
  ClientSent sent() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fjr
