#pragma once
// What the launcher sees of one lane besides the LaneClient: every node's LaneStatus
// announcements (role, pid, host, state, counters) and the controller's progress acks (for the
// step time of the transport section of summary.json). Used for external nodes (attached, not
// started): the launcher waits for them, names their host and pid, and ends the episode as
// peer_lost when one announces it is stopping or goes silent.
//
// Whose status counts: once the claim pinned the lane's participants (pin()), only the pinned
// writer of each role; before, for a node the launcher started (expect()), only a writer that
// announces that host and pid. Anything else is ignored and counted (ignored()), so that a
// forged status never names a node in summary.json, and progress acks count only from the
// pinned controller.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane_client.hpp"

namespace fjr {

struct SeenNode {
  std::string role;  // plant, reference, controller
  std::int32_t pid = 0;
  std::string host;
  std::string version;
  std::uint8_t state = 0;     // wire::LANE_*
  std::int64_t last_ns = 0;   // monotonic time of the latest announcement
  std::uint64_t heard = 0;    // announcements so far
  wire::CounterSet counters;  // since the node started
  // From the pinned writer, or from one that announces the expected host and pid: what the
  // summary may show. False for an external node before the claim pinned it.
  bool trusted = false;
};

// Median and 99th percentile of the time per step, from the controller's progress acks (one
// every 32 steps): each block's duration over its number of steps.
struct StepTimes {
  double median_us = 0, p99_us = 0;
  std::size_t blocks = 0;
};

class LaneWatch {
 public:
  // Creates the readers on p (before p.enable(): the launcher's participant defers it), in the
  // partitions of `scope` (lane_partition, status_partition).
  LaneWatch(Participant& p, std::uint32_t lane, const std::string& scope = "");
  ~LaneWatch();
  LaneWatch(const LaneWatch&) = delete;
  LaneWatch& operator=(const LaneWatch&) = delete;

  // The node of `role` ("plant", ...) as its status last said (see above whose status counts).
  std::optional<SeenNode> node(const std::string& role) const;
  // Progress of the episodes with this run nonce only (LaneClient::nonce()).
  void track_nonce(std::uint64_t nonce);
  // The process the launcher started for `role` (wire::ROLE_*).
  void expect(std::uint8_t role, const std::string& host, std::int32_t pid);
  // The claimed participants (LaneClient::on_claimed): from now on only their status counts.
  void pin(const std::vector<LanePeer>& peers);
  StepTimes step_times() const;
  // Status and progress acks of the lane from other writers, ignored.
  std::uint64_t ignored() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "plant of lane 0 (pid 123 on host robot)"
std::string describe_node(const SeenNode& n, std::uint32_t lane);

}  // namespace fjr
