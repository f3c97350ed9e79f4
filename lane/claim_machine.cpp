#include "fjr/lane/claim_machine.hpp"

#include <algorithm>

#include "fjr/core/names.hpp"
#include "fjr/core/text.hpp"

namespace fjr {

namespace {
std::int64_t to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}
std::string role_s(std::size_t r) {
  return std::string(names::kLaneRoles[r]);
}
}  // namespace

ClaimMachine::ClaimMachine(std::uint32_t lane, const ClaimTimes& t, std::int64_t start_ns)
    : lane_s_("lane " + std::to_string(lane)),
      start_ns_(start_ns),
      settle_ns_(to_ns(t.settle_s)),
      ready_ns_(to_ns(t.ready_s)),
      ready_s_(t.ready_s),
      pacer_(to_ns(t.resend_s)) {}

void ClaimMachine::answer(std::size_t role, const std::string& writer_prefix, const ClaimNode& n) {
  answers_.at(role)[writer_prefix] = n;
}

// Two participants for one role first (both named), then a busy node.
std::string ClaimMachine::refusal() const {
  for (std::size_t r = 0; r < kRoles; ++r) {
    if (answers_[r].size() < 2) continue;
    std::string who;
    for (const auto& [pre, an] : answers_[r])
      who += (who.empty() ? "" : "; ") +
             (an.busy
                  ? "GUID prefix " + pre + ", " + an.detail
                  : "host " + an.host + ", pid " + std::to_string(an.pid) + ", GUID prefix " + pre);
    return std::to_string(answers_[r].size()) + " " + role_s(r) + " nodes answer on " + lane_s_ +
           " (" + who + "): refused, stop all but one";
  }
  for (std::size_t r = 0; r < kRoles; ++r)
    for (const auto& [pre, an] : answers_[r])
      if (an.busy)
        return lane_s_ + " is busy: its " + role_s(r) + " (GUID prefix " + pre + ") is " +
               an.detail;
  return "";
}

// The order of the checks: a refusal, the end of the settle window, the timeout, the claim.
ClaimMachine::Action ClaimMachine::step(std::int64_t now) {
  Action a;
  if (std::string why = refusal(); !why.empty()) {
    a.what = Do::refuse;
    a.text = std::move(why);
    return a;
  }
  const bool all =
      std::all_of(answers_.begin(), answers_.end(), [](const auto& m) { return !m.empty(); });
  if (all && all_at_ns_ < 0) all_at_ns_ = now;
  if (all && now - all_at_ns_ >= settle_ns_) {
    a.what = Do::claimed;
    return a;
  }
  if (now - start_ns_ > ready_ns_) {
    std::string missing;
    for (std::size_t r = 0; r < kRoles; ++r)
      if (answers_[r].empty()) missing += (missing.empty() ? "" : ", ") + role_s(r);
    a.what = Do::timeout;
    a.text = "no answer to the claim from the " + missing + " of " + lane_s_ + " within " +
             secs(ready_s_) + " s";
    return a;
  }
  if (pacer_.due(now)) {
    pacer_.sent(now);
    a.what = Do::send_claim;
  }
  // Until the next claim is due, the settle window ends or the timeout (1 ms after it), at
  // least 1 ms.
  std::int64_t wake = pacer_.next_ns(now);
  if (all_at_ns_ >= 0) wake = std::min(wake, all_at_ns_ + settle_ns_);
  wake = std::min(wake, start_ns_ + ready_ns_ + 1'000'000);
  a.wake_ns = std::max(wake, now + 1'000'000);
  return a;
}

const std::string& ClaimMachine::prefix(std::size_t role) const {
  static const std::string none;
  const auto& a = answers_.at(role);
  return a.empty() ? none : a.begin()->first;
}
const ClaimNode& ClaimMachine::node(std::size_t role) const {
  static const ClaimNode none;
  const auto& a = answers_.at(role);
  return a.empty() ? none : a.begin()->second;
}

}  // namespace fjr
