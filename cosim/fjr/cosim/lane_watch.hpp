#pragma once
// What the launcher sees of one lane besides the LaneClient: every node's LaneStatus
// announcements (role, pid, host, state, counters) and the controller's progress acks (for the
// step time of the transport section of summary.json). Used for external nodes (attached, not
// started): the launcher waits for them, names their host and pid, and ends the episode as
// peer_lost when one announces it is stopping or goes silent.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/cosim/dds.hpp"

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

  std::optional<SeenNode> node(const std::string& role) const;
  // Progress of the episodes with this run nonce only (LaneClient::nonce()).
  void track_nonce(std::uint64_t nonce);
  StepTimes step_times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "plant of lane 0 (pid 123 on host robot)"
std::string describe_node(const SeenNode& n, std::uint32_t lane);

}  // namespace fjr
