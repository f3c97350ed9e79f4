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
#include "fjr/controller/controller_role.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/timeouts.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

struct ClientRunOptions {
  Timeouts timeouts;  // ready_s, step_s (sent to the nodes in the spec), status_loss_s, ...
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

// Owns its endpoints on a participant; runs episodes one after the other. The run nonce is
// random per LaneClient.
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
