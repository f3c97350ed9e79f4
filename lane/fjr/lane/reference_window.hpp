#pragma once
// The controller node's window of reference steps (DDS-free). The reference node streams
// ReferenceSample chunks ahead of the controller; the window keeps the steps k in
// [expect, N] that have arrived, hands out step k when PlantState(k) is there, and says when a
// chunk is late: the controller holds PlantState(expect) but not ReferenceData(expect) for
// longer than kRerequestNs since it began to wait, so it asks the reference to send again
// from `expect` (the reliable stream lost nothing, but a resent chunk after a reference restart
// or a dropped discovery can be needed).
#include <cstdint>
#include <map>

#include "fjr/core/step_data.hpp"

namespace fjr {

class ReferenceWindow {
 public:
  static constexpr std::int64_t kRerequestNs = 50'000'000;

  // A new episode of N = last_step steps (steps 0..N); the wait starts at `now`.
  void reset(std::int64_t last_step, std::int64_t now = 0);
  // Whether step k is wanted: expect <= k <= N and not held yet (else a duplicate).
  bool wants(std::int64_t k, std::int64_t expect) const;
  void put(std::int64_t k, const ReferenceData& d);
  // Step k, or nullptr when it has not arrived.
  const ReferenceData* find(std::int64_t k) const;
  // Steps up to and including k are done: dropped.
  void consume_through(std::int64_t k);
  // The controller got PlantState(expect) at `now` (or started): the wait for its reference
  // step starts again.
  void waiting_from(std::int64_t now) { wait_from_ns_ = now; }
  // The late-chunk rule: true (and the wait restarts at `now`) when the controller holds a
  // state (have_state), step `expect` is missing and the wait is older than kRerequestNs.
  bool rerequest_due(std::int64_t now, std::int64_t expect, bool have_state);
  std::size_t size() const { return refs_.size(); }

 private:
  std::map<std::int64_t, ReferenceData> refs_;
  std::int64_t last_step_ = 0;
  std::int64_t wait_from_ns_ = 0;
};

}  // namespace fjr
