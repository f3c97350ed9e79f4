#pragma once
// The client's claim of a lane as a state machine, DDS-free (docs/wire.md, "Who a lane obeys").
// The client sends Control(claim) until every role answered and then for the settle window
// longer, so that a second node of a role shows up; it refuses the lane when a node serves
// another client (Ack(busy)) or two participants answer for one role (both named), and gives up
// when a role has not answered within the ready timeout. The claim goes out at once and then at
// most once per resend period (ResendPacer), however often the answers wake the wait.
//
// LaneClient (lane/lane_client.cpp) feeds it the answers that passed its own checks (this lane,
// this run's nonce, the expected process) and does what step() says. Roles are indices of
// names::kLaneRoles (0 plant, 1 reference, 2 controller); times are integer nanoseconds.
#include <array>
#include <cstdint>
#include <map>
#include <string>

#include "fjr/lane/resend_pacer.hpp"

namespace fjr {

struct ClaimTimes {
  double settle_s = 0.25;  // after the last role answered, wait this long for a second node
  double ready_s = 10.0;   // every role answers within this
  double resend_s = 0.1;   // at most one claim per this period
};

// One participant's answer to the claim.
struct ClaimNode {
  bool busy = false;  // Ack(busy): it serves another client
  std::string host;
  std::int32_t pid = 0;
  std::string detail;  // busy: who owns it, as the answer says
};

class ClaimMachine {
 public:
  static constexpr std::size_t kRoles = 3;
  enum class Do {
    wait,        // nothing to do before wake_ns (or an answer)
    send_claim,  // send Control(claim) now, then wait until wake_ns
    refuse,      // a busy node or two nodes of one role: refuse the lane, text says why
    claimed,     // every role answered by one node each, the settle window is over
    timeout,     // a role did not answer within ready_s; text says which
  };
  struct Action {
    Do what = Do::wait;
    std::string text;
    std::int64_t wake_ns = 0;  // wait, send_claim: look again at the latest then
  };

  ClaimMachine(std::uint32_t lane, const ClaimTimes& t, std::int64_t start_ns);

  // The answer of the participant with GUID prefix `writer_prefix` for `role` (a later answer
  // of the same participant replaces its earlier one).
  void answer(std::size_t role, const std::string& writer_prefix, const ClaimNode& n);
  // What to do at now_ns. A send_claim is counted as sent.
  Action step(std::int64_t now_ns);

  // Once claimed: the GUID prefix and the answer of role r's node.
  const std::string& prefix(std::size_t role) const;
  const ClaimNode& node(std::size_t role) const;
  std::uint64_t claims_sent() const { return pacer_.count(); }

 private:
  std::string refusal() const;  // "" when nothing is refused
  std::string lane_s_;
  std::int64_t start_ns_, settle_ns_, ready_ns_;
  double ready_s_;
  ResendPacer pacer_;
  std::int64_t all_at_ns_ = -1;                                   // when every role had answered
  std::array<std::map<std::string, ClaimNode>, kRoles> answers_;  // per role, by writer prefix
};

}  // namespace fjr
