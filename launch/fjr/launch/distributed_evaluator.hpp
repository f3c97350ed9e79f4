#pragma once
// EpisodeEvaluator over DDS: runs the optimiser's episodes on the live lanes of a domain.
//
// * Lanes are discovered from their LaneStatus announcements (topics fjr/lane_status/<role>): a
//   lane is live when its plant, reference and controller all announce themselves (not
//   stopping) and were heard within timeouts.status_loss_s. discover() waits up to
//   discovery_timeout_s for the expected number of lanes, then goes on with what is live (at
//   least one). Lanes that appear later are picked up at the next batch.
// * A lane is whoever the optimiser started or claimed, nothing else: only lane ids
//   0 .. expected_lanes-1 count; for a lane whose nodes were started by `fjr optimize`
//   (expected_nodes), only the status and claim answers of those processes (host and pid);
//   once a lane is claimed, only its pinned participants. Any other status, claim answer, ack
//   or result is ignored and counted (ignored(): the log and summary.json's optimizer.ignored).
// * One LaneClient per lane, all on one participant that the evaluator owns. The independent
//   episodes of a batch run in parallel, one thread per idle lane (entities are created only on
//   the caller's thread, never inside a listener callback), handed out round robin. With more
//   lanes than episodes and split_ensembles on, an ensemble's members are spread over the lanes
//   and their results put back together in order.
// * A lane that fails mid-episode (peer_lost, timeout, rejected) is marked dead and the episode
//   is re-run on another live lane, at most max_attempts runs per episode. When no lane is
//   left the episode's members come back with Status::peer_lost and a reason that starts with
//   "no live lane". A dead lane gets another chance only when it is the last one and all three
//   of its nodes have announced themselves again after the failure (a transient fault).
// * SIGINT/SIGTERM (stop_requested()) abort the running episodes (Status::timeout, reason
//   "interrupted by signal ...") and nothing more is dispatched.
// The episode mathematics is the same role code as InProcessEvaluator: the results are
// bit-identical to it, whatever lane ran an episode and how often.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/optimizer/evaluator.hpp"

namespace fjr {

struct DistributedEvaluatorOptions {
  int expected_lanes = 1;
  double discovery_timeout_s = 30.0;  // wait this long for expected_lanes live lanes
  // Per episode: ready barrier, step timeout; a node silent on the status topic for
  // timeouts.status_loss_s is lost.
  Timeouts timeouts;
  int max_attempts = 3;  // runs of one episode at most (first run + re-runs)
  // With more usable lanes than episodes in a batch, spread an ensemble's members over lanes.
  // Off by default: on a 2-core host the lanes are CPU-bound and splitting was slower
  // (bench/bench_optimize.py); it pays where the lanes run on other cores or hosts.
  bool split_ensembles = false;
  // 0: no limit. 1: every member is an episode of its own (B = 1; the benchmark's baseline).
  int max_members_per_episode = 0;
  // Lane ids whose client endpoints are created before the participant announces itself
  // (the launcher knows them; any other live lane is still found). Only a speed-up of matching.
  std::vector<std::uint32_t> prepare_lanes;
  // Run scope of the lanes (their partitions, lane_partition); "" for lanes started without.
  std::string scope;
  // The processes `fjr optimize` started, per lane and role (wire::ROLE_*): the only ones that
  // count for that lane and role. Roles not given (external nodes) take whoever answers the
  // claim alone.
  std::map<std::uint32_t, std::map<std::uint8_t, LaneNodeId>> expected_nodes;
  std::ostream* log = nullptr;  // lane discovery, failures and re-runs
};

class DistributedEvaluator final : public EpisodeEvaluator {
 public:
  // Creates the participant (loopback-only unless dds.profile says otherwise) and the status
  // reader. Throws DdsError.
  DistributedEvaluator(const DdsOptions& dds, const DistributedEvaluatorOptions& opt);
  ~DistributedEvaluator() override;
  DistributedEvaluator(const DistributedEvaluator&) = delete;
  DistributedEvaluator& operator=(const DistributedEvaluator&) = delete;

  // Waits for the lanes (see above); returns the number of live lanes; throws DdsError when
  // none is live after the timeout, or when interrupted.
  int discover();

  std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& episodes) override;
  std::string mode() const override { return "distributed"; }
  int lanes() const override;  // live lanes that are not dead

  // Lane ids in use (with a client, not dead).
  std::vector<std::uint32_t> live_lane_ids() const;
  std::uint64_t episodes_run() const;  // runs on lanes, re-runs included
  std::uint64_t reruns() const;
  std::string timing_text() const;  // mean wall, ready barrier and stepping time per lane run
  // Samples ignored because their writer is not a lane's (see above), by kind; and as one line.
  std::vector<std::pair<std::string, std::uint64_t>> ignored() const override;
  std::string ignored_text() const;

  // Asks every known lane's nodes to exit (Control(shutdown)), then waits up to wait_s for
  // their STOPPING announcements.
  void shutdown_lanes(double wait_s = 1.0);
  // Frees every lane's nodes for other clients without stopping them (external nodes).
  void release_lanes();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fjr
