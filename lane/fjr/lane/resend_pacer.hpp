#pragma once
// How often a client sends a control-plane message again while it waits for the answers
// (DDS-free): the claim until every role answered and the settle window ended, the EpisodeSpec
// until every node is ready (lane_client.cpp). The wait wakes on every answer; without a limit
// each wake sent the message again, and the answers to it woke the wait again (581 claims and
// about 1,700 answers in the 0.25 s settle window, about 3,000 specs a second at the ready
// barrier). Now the message goes out at once, then at most once per period (0.1 s: about 10 a
// second), however often the wait wakes.
#include <cstdint>

namespace fjr {

class ResendPacer {
 public:
  explicit ResendPacer(std::int64_t period_ns) : period_ns_(period_ns > 0 ? period_ns : 1) {}

  // True when nothing was sent yet or the last send is at least one period old.
  bool due(std::int64_t now) const { return sent_ == 0 || now - last_ns_ >= period_ns_; }
  // The message went out at `now`.
  void sent(std::int64_t now) {
    last_ns_ = now;
    ++sent_;
  }
  // When the next send is due (now, if nothing was sent yet).
  std::int64_t next_ns(std::int64_t now) const { return sent_ == 0 ? now : last_ns_ + period_ns_; }
  std::uint64_t count() const { return sent_; }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace fjr
