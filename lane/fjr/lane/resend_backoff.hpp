#pragma once
// When a node sends a per-step message again (DDS-free; the plant's PlantState(k), the
// controller's ControlCommand(k)). The per-step topics are best effort: a message that nobody
// answered is sent again after d_1 = 2 ms, then after d_{i+1} = min(2 d_i, 320 ms). A round
// trip takes 0.05-0.2 ms on loopback, so a lost step is repaired after about 2 ms (20 ms made
// the R = 10 episode several times slower at 10 % loss); a spurious resend is harmless (the
// peer answers duplicates from its cache or ignores them).
#include <algorithm>
#include <cstdint>

namespace fjr {

class ResendBackoff {
 public:
  static constexpr std::int64_t kFirstNs = 2'000'000;  // d_1
  static constexpr std::int64_t kMaxNs = 320'000'000;  // the backoff limit

  // A new message went out at `now`: the next resend is due after d_1.
  void sent(std::int64_t now) {
    last_ns_ = now;
    interval_ns_ = kFirstNs;
  }
  // True when nothing has been sent for longer than the current interval.
  bool due(std::int64_t now) const { return now - last_ns_ > interval_ns_; }
  // The message went out again at `now`: the interval doubles, up to kMaxNs.
  void resent(std::int64_t now) {
    last_ns_ = now;
    interval_ns_ = std::min(2 * interval_ns_, kMaxNs);
  }
  std::int64_t interval_ns() const { return interval_ns_; }

 private:
  std::int64_t last_ns_ = 0;
  std::int64_t interval_ns_ = kFirstNs;
};

}  // namespace fjr
