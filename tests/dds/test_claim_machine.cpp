// The client's claim of a lane as a state machine (lane/fjr/lane/claim_machine.hpp), on integer
// nanosecond time: answers per role, the settle window, busy and duplicate refusals, the
// timeout, the claim's pace. The texts are the ones LaneClient reports (a tested contract).
#include <gtest/gtest.h>

#include "fjr/lane/claim_machine.hpp"

using namespace fjr;
using Do = ClaimMachine::Do;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 5'000 * kMs;  // the claim starts here (any origin)

ClaimTimes times() {
  ClaimTimes t;
  t.settle_s = 0.25;
  t.ready_s = 2.0;
  t.resend_s = 0.1;
  return t;
}
ClaimNode claimed_by(const std::string& host, std::int32_t pid) {
  ClaimNode n;
  n.host = host;
  n.pid = pid;
  return n;
}
void answer_all(ClaimMachine& m) {
  m.answer(0, "0f0a", claimed_by("h", 11));
  m.answer(1, "0f0b", claimed_by("h", 12));
  m.answer(2, "0f0c", claimed_by("h", 13));
}
}  // namespace

TEST(ClaimMachine, SendsTheClaimAtOnceThenAtMostOncePerResendPeriod) {
  ClaimMachine m(0, times(), kT0);
  int sent = 0;
  for (std::int64_t t = kT0; t < kT0 + 1000 * kMs; t += kMs)  // woken every ms for 1 s
    if (m.step(t).what == Do::send_claim) ++sent;
  EXPECT_EQ(sent, 10);
  EXPECT_EQ(m.claims_sent(), 10u);
  const auto a = m.step(kT0 + 1000 * kMs);
  EXPECT_EQ(a.what, Do::send_claim);  // 1 s: the 11th is due
  EXPECT_EQ(a.wake_ns, kT0 + 1100 * kMs);
}

TEST(ClaimMachine, ClaimedOnlyAfterTheSettleWindowFollowingTheLastRole) {
  ClaimMachine m(3, times(), kT0);
  EXPECT_EQ(m.step(kT0).what, Do::send_claim);
  m.answer(0, "0f0a", claimed_by("h", 11));
  m.answer(1, "0f0b", claimed_by("h", 12));
  EXPECT_NE(m.step(kT0 + 50 * kMs).what, Do::claimed);
  m.answer(2, "0f0c", claimed_by("h", 13));
  const auto a = m.step(kT0 + 60 * kMs);  // every role: the settle window starts
  EXPECT_EQ(a.what, Do::wait);
  EXPECT_EQ(a.wake_ns, kT0 + 100 * kMs);  // the next claim comes before the window's end
  EXPECT_NE(m.step(kT0 + 309 * kMs).what, Do::claimed);
  EXPECT_EQ(m.step(kT0 + 310 * kMs).what, Do::claimed);
  EXPECT_EQ(m.prefix(2), "0f0c");
  EXPECT_EQ(m.node(1).pid, 12);
  EXPECT_EQ(m.node(0).host, "h");
}

TEST(ClaimMachine, TwoPlantsAreRefusedNamingBoth) {
  ClaimMachine m(0, times(), kT0);
  m.step(kT0);
  answer_all(m);
  ClaimNode other = claimed_by("box", 99);
  m.answer(0, "01ff", other);
  const auto a = m.step(kT0 + 10 * kMs);
  EXPECT_EQ(a.what, Do::refuse);
  EXPECT_EQ(a.text,
            "2 plant nodes answer on lane 0 (host box, pid 99, GUID prefix 01ff; host h, pid 11, "
            "GUID prefix 0f0a): refused, stop all but one");
}

TEST(ClaimMachine, ASecondAnswerOfTheSameParticipantIsNotASecondNode) {
  ClaimMachine m(0, times(), kT0);
  m.step(kT0);
  answer_all(m);
  EXPECT_NE(m.step(kT0 + kMs).what, Do::claimed);  // every role: the settle window starts
  m.answer(0, "0f0a", claimed_by("h", 11));
  EXPECT_EQ(m.step(kT0 + 260 * kMs).what, Do::claimed);
}

TEST(ClaimMachine, ABusyNodeIsRefusedNamingItsOwner) {
  ClaimMachine m(7, times(), kT0);
  m.step(kT0);
  ClaimNode busy = claimed_by("h", 12);
  busy.busy = true;
  busy.detail = "owned by nonce 42 (host other, pid 5)";
  m.answer(1, "0f0b", busy);
  const auto a = m.step(kT0 + kMs);
  EXPECT_EQ(a.what, Do::refuse);
  EXPECT_EQ(a.text,
            "lane 7 is busy: its reference (GUID prefix 0f0b) is owned by nonce 42 (host other, "
            "pid 5)");
}

TEST(ClaimMachine, TimesOutNamingTheRolesThatDidNotAnswer) {
  ClaimMachine m(2, times(), kT0);
  m.step(kT0);
  m.answer(1, "0f0b", claimed_by("h", 12));
  const auto w = m.step(kT0 + 1950 * kMs);
  EXPECT_EQ(w.wake_ns, kT0 + 2001 * kMs);                 // wakes for the timeout
  EXPECT_NE(m.step(kT0 + 2000 * kMs).what, Do::timeout);  // exactly ready_s: not yet
  const auto a = m.step(kT0 + 2000 * kMs + 1);
  EXPECT_EQ(a.what, Do::timeout);
  EXPECT_EQ(a.text, "no answer to the claim from the plant, controller of lane 2 within 2 s");
}

TEST(ClaimMachine, ARefusalComesBeforeTheEndOfTheSettleWindowAndTheTimeout) {
  ClaimMachine m(0, times(), kT0);
  m.step(kT0);
  answer_all(m);
  m.step(kT0 + kMs);
  m.answer(2, "0f0d", claimed_by("h", 14));
  EXPECT_EQ(m.step(kT0 + 5000 * kMs).what, Do::refuse);
}
