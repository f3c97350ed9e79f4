// The DDS-free pieces of the lane protocol: resend backoff and pacer, reference window, trace
// chunker.
#include <gtest/gtest.h>

#include <vector>

#include "fjr/lane/reference_window.hpp"
#include "fjr/lane/resend_backoff.hpp"
#include "fjr/lane/resend_pacer.hpp"
#include "fjr/lane/trace_chunker.hpp"

using namespace fjr;

namespace {
constexpr std::int64_t kMs = 1'000'000;

ReferenceData ref_at(std::int64_t k) {
  ReferenceData d;
  d.step = k;
  d.at_step[0] = static_cast<double>(k);
  return d;
}

TraceRow row_at(std::int64_t k) {
  TraceRow r;
  r.step = k;
  r.t = static_cast<double>(k);
  return r;
}
}  // namespace

TEST(ResendBackoff, FirstResendAfterTwoMillisecondsThenDoublingUpTo320) {
  ResendBackoff b;
  b.sent(0);
  EXPECT_FALSE(b.due(2 * kMs));  // strictly later than the interval
  EXPECT_TRUE(b.due(2 * kMs + 1));
  std::vector<std::int64_t> intervals;
  std::int64_t now = 0;
  for (int i = 0; i < 10; ++i) {
    intervals.push_back(b.interval_ns());
    now += b.interval_ns() + 1;
    ASSERT_TRUE(b.due(now));
    b.resent(now);
    EXPECT_FALSE(b.due(now + b.interval_ns()));
  }
  const std::vector<std::int64_t> want = {2 * kMs,  4 * kMs,   8 * kMs,   16 * kMs,  32 * kMs,
                                          64 * kMs, 128 * kMs, 256 * kMs, 320 * kMs, 320 * kMs};
  EXPECT_EQ(intervals, want);
}

TEST(ResendBackoff, NewMessageResetsTheIntervalToTwoMilliseconds) {
  ResendBackoff b;
  b.sent(0);
  b.resent(10 * kMs);
  b.resent(20 * kMs);
  EXPECT_EQ(b.interval_ns(), 8 * kMs);
  b.sent(30 * kMs);
  EXPECT_EQ(b.interval_ns(), 2 * kMs);
  EXPECT_TRUE(b.due(32 * kMs + 1));
}

TEST(ResendPacer, FirstAtOnceThenAtMostOncePerPeriod) {
  ResendPacer p(100 * kMs);
  EXPECT_TRUE(p.due(5 * kMs));  // nothing sent yet
  EXPECT_EQ(p.next_ns(5 * kMs), 5 * kMs);
  p.sent(5 * kMs);
  EXPECT_FALSE(p.due(5 * kMs));
  EXPECT_FALSE(p.due(105 * kMs - 1));
  EXPECT_TRUE(p.due(105 * kMs));
  EXPECT_EQ(p.next_ns(50 * kMs), 105 * kMs);
  EXPECT_EQ(p.count(), 1u);
}

// The claim and spec loops wake on every answer (here every 10 us for 2 s, the storm of
// issue 21): the message still goes out at most once per period, about 10 a second.
TEST(ResendPacer, WakingOnEveryAnswerSendsAboutTenASecond) {
  ResendPacer p(100 * kMs);
  for (std::int64_t now = 0; now <= 2000 * kMs; now += kMs / 100)
    if (p.due(now)) p.sent(now);
  EXPECT_EQ(p.count(), 21u);  // at 0, 100, ..., 2000 ms
}

TEST(ReferenceWindow, KeepsStepsFromExpectToLastAndCountsTheRestAsDuplicates) {
  ReferenceWindow w;
  w.reset(/*last_step=*/40);
  EXPECT_TRUE(w.wants(0, 0));
  EXPECT_TRUE(w.wants(40, 0));
  EXPECT_FALSE(w.wants(41, 0));  // beyond N
  w.put(5, ref_at(5));
  EXPECT_FALSE(w.wants(5, 0));  // already held
  EXPECT_FALSE(w.wants(3, 4));  // before the step the controller expects
  ASSERT_NE(w.find(5), nullptr);
  EXPECT_EQ(w.find(5)->at_step[0], 5.0);
  EXPECT_EQ(w.find(6), nullptr);
}

TEST(ReferenceWindow, ConsumingStepKDropsEveryStepUpToK) {
  ReferenceWindow w;
  w.reset(100);
  for (std::int64_t k = 0; k < 10; ++k) w.put(k, ref_at(k));
  w.consume_through(4);
  EXPECT_EQ(w.size(), 5u);
  EXPECT_EQ(w.find(4), nullptr);
  ASSERT_NE(w.find(5), nullptr);
  w.reset(100);
  EXPECT_EQ(w.size(), 0u);
}

TEST(ReferenceWindow, LateChunkIsRequestedAgainOnlyWithAStateAfter50ms) {
  ReferenceWindow w;
  w.reset(100, 0);
  w.waiting_from(0);
  // No state held: never a re-request.
  EXPECT_FALSE(w.rerequest_due(200 * kMs, 7, false));
  w.waiting_from(1000 * kMs);
  EXPECT_FALSE(w.rerequest_due(1050 * kMs, 7, true));     // exactly 50 ms: not yet
  EXPECT_TRUE(w.rerequest_due(1050 * kMs + 1, 7, true));  // later: ask again
  EXPECT_FALSE(w.rerequest_due(1060 * kMs, 7, true));     // and the wait restarts
  EXPECT_TRUE(w.rerequest_due(1100 * kMs + 2, 7, true));
  // The step arrived: nothing to ask.
  w.put(7, ref_at(7));
  EXPECT_FALSE(w.rerequest_due(5000 * kMs, 7, true));
}

TEST(TraceChunker, FullBuffersGoOutPerMemberAndFlushSendsTheRestInMemberOrder) {
  struct Out {
    std::uint32_t m, index;
    std::vector<std::int64_t> steps;
  };
  std::vector<Out> out;
  TraceChunker c(4, [&](std::uint32_t m, std::uint32_t index, const std::vector<TraceRow>& rows) {
    Out o{m, index, {}};
    for (const auto& r : rows) o.steps.push_back(r.step);
    out.push_back(o);
  });
  c.reset({3, 1});
  for (std::int64_t k = 0; k < 6; ++k) {
    c.add(3, row_at(k));
    c.add(1, row_at(100 + k));
    c.add(2, row_at(200 + k));  // not traced: dropped
  }
  ASSERT_EQ(out.size(), 2u);  // one full chunk of each member
  EXPECT_EQ(out[0].m, 3u);
  EXPECT_EQ(out[0].index, 0u);
  EXPECT_EQ(out[0].steps, (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(out[1].m, 1u);
  EXPECT_EQ(out[1].index, 1u);
  c.flush();
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[2].m, 1u);  // members in increasing order
  EXPECT_EQ(out[2].steps, (std::vector<std::int64_t>{104, 105}));
  EXPECT_EQ(out[3].m, 3u);
  EXPECT_EQ(out[3].index, 3u);
  EXPECT_EQ(c.chunks(), 4u);
  c.flush();  // nothing left
  EXPECT_EQ(out.size(), 4u);
  c.reset({});
  c.add(3, row_at(0));
  c.flush();
  EXPECT_EQ(c.chunks(), 0u);
}

TEST(TraceChunker, ChunksOfTraceChunkRowsRows) {
  std::vector<std::size_t> sizes;
  TraceChunker c(256, [&](std::uint32_t, std::uint32_t, const std::vector<TraceRow>& rows) {
    sizes.push_back(rows.size());
  });
  c.reset({0});
  for (std::int64_t k = 0; k <= 1000; ++k) c.add(0, row_at(k));
  c.flush();
  EXPECT_EQ(sizes, (std::vector<std::size_t>{256, 256, 256, 233}));
}
