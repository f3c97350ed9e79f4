// Real-time paced episodes over DDS (three node processes on loopback): wall time, identity
// with lock step when no deadline is missed, the controller delay hook reported as exactly those
// misses (hold: the same bits as an in-process run holding at those steps; fail: deadline_missed
// at the first), and the plant's watchdog when the controller is SIGSTOPped. Each case has its
// own domain id (kDomainBase + n); timing bounds leave room for a loaded 2-core machine.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "../support/dds_runs.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/runtime/output.hpp"
#include "fjr/runtime/runners.hpp"

namespace {

using namespace fjr;
using namespace fjr::testing;

constexpr int kDomainBase = 190;

Scenario scenario(const char* file, int domain, double T_s) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/" + file);
  s.dds.domain_id = domain;
  s.episode.steps = static_cast<std::int64_t>(T_s * 1e9 + 0.5) / s.episode.h_ns;
  s.episode.pacing.mode = PacingMode::realtime;
  return s;
}

void print_timing(const char* what, const TimingSummary& t) {
  std::printf(
      "%s: wall %.4f s, rtf %.4f, latency median %.1f us p99 %.1f us max %.1f us, %llu misses, "
      "%llu held\n",
      what, static_cast<double>(t.wall_ns) * 1e-9, t.rtf_achieved,
      static_cast<double>(t.latency_median_ns) * 1e-3, static_cast<double>(t.latency_p99_ns) * 1e-3,
      static_cast<double>(t.latency_max_ns) * 1e-3, static_cast<unsigned long long>(t.misses),
      static_cast<unsigned long long>(t.held_steps));
}

TEST(RealTime, TwoSecondEpisodeTakesTwoSecondsAndMatchesLockStep) {
  // paper_r10, h = 1 ms, T = 2 s; deadline 0.9 ms so that a loaded machine rarely misses. When
  // it does, J must equal the in-process run holding at exactly the reported steps.
  Scenario s = scenario("paper_r10.yaml", kDomainBase + 0, 2.0);
  s.episode.pacing.deadline_ns = 900'000;
  s.episode.pacing.watchdog_ns = 1'000'000'000;  // a loaded machine pauses processes for ms
  const RunResult d = distributed(s);
  ASSERT_EQ(d.out.members.size(), 1u);
  ASSERT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
  ASSERT_TRUE(d.out.timing);
  const TimingSummary& t = *d.out.timing;
  print_timing("2 s at rtf 1", t);
  EXPECT_EQ(t.steps, 2000);
  EXPECT_GE(t.wall_ns, 2'000'000'000);
  EXPECT_LT(t.wall_ns, 2'100'000'000);  // within 5 %
  EXPECT_NEAR(t.rtf_achieved, 1.0, 0.05);
  EXPECT_GT(t.latency_median_ns, 0);
  Scenario lock = s;
  lock.episode.pacing = PacingSpec{};
  if (t.misses == 0) {
    EXPECT_TRUE(t.lockstep_identical());
    expect_member_identical(d, in_process(lock), 0, 0);
  } else if (t.misses <= static_cast<std::uint64_t>(kMaxReportedMisses)) {
    std::printf("%llu natural misses on this machine: comparing with held steps\n",
                static_cast<unsigned long long>(t.misses));
    EXPECT_FALSE(t.lockstep_identical());
    const EpisodeOutcome held = run_in_process(lock.episode, {}, {0}, 1, t.miss_steps);
    EXPECT_TRUE(same_bits(d.out.members[0].J, held.members[0].J));
  } else {  // more misses than the summary lists: only the clock can be checked
    std::printf("%llu natural misses on this machine (load): J not compared\n",
                static_cast<unsigned long long>(t.misses));
    EXPECT_FALSE(t.lockstep_identical());
  }
}

// h = 10 ms (affine hold), deadline 4 ms, the controller 8 ms late at the delayed steps. A
// loaded machine may add misses of its own (they are held too, and compared as such).
constexpr std::int64_t kDeadlineNs = 4'000'000;
constexpr std::int64_t kDelayUs = 8000;
constexpr std::int64_t kLateMin = kDelayUs * 1000 - kDeadlineNs;  // 4 ms
// + round trip and scheduling: on this machine under load 18 (2 cores) p99 latency was 17 ms
constexpr std::int64_t kLateMax = kLateMin + 15'000'000;
const std::vector<std::int64_t> kDelayed{30, 90, 150};

LaunchOptions delayed(const std::string& steps) {
  LaunchOptions o;
  o.controller_args = {"--test-delay-steps", steps, "--test-delay-us", std::to_string(kDelayUs)};
  return o;
}

TEST(RealTime, DelayedRepliesAreExactlyTheMissesAndHoldMatchesInProcessHold) {
  Scenario s = scenario("paper_r10_affine_10ms.yaml", kDomainBase + 1, 2.0);
  s.episode.pacing.deadline_ns = kDeadlineNs;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  s.episode.pacing.on_miss = OnMiss::hold;
  const RunResult d = distributed(s, delayed("30,90,150"));
  ASSERT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
  ASSERT_TRUE(d.out.timing);
  const TimingSummary& t = *d.out.timing;
  print_timing("hold, delayed 30, 90, 150", t);
  ASSERT_LE(t.misses, static_cast<std::uint64_t>(kMaxReportedMisses));
  std::size_t found = 0;
  for (std::size_t i = 0; i < t.miss_steps.size(); ++i) {
    const bool delayed_step =
        std::find(kDelayed.begin(), kDelayed.end(), t.miss_steps[i]) != kDelayed.end();
    if (!delayed_step) {
      std::printf("a miss of this loaded machine at step %lld\n",
                  static_cast<long long>(t.miss_steps[i]));
      continue;
    }
    ++found;
    EXPECT_GE(t.miss_lateness_ns[i], kLateMin) << "step " << t.miss_steps[i];
    EXPECT_LT(t.miss_lateness_ns[i], kLateMax) << "step " << t.miss_steps[i];
  }
  EXPECT_EQ(found, kDelayed.size());  // every delayed step is reported, with its lateness
  EXPECT_EQ(t.held_steps, t.misses);
  EXPECT_FALSE(t.lockstep_identical());
  Scenario lock = s;
  lock.episode.pacing = PacingSpec{};
  const EpisodeOutcome held = run_in_process(lock.episode, {}, {0}, 1, t.miss_steps);
  const EpisodeOutcome plain = run_in_process(lock.episode);
  EXPECT_TRUE(same_bits(d.out.members[0].J, held.members[0].J))
      << d.out.members[0].J << " vs " << held.members[0].J;
  EXPECT_FALSE(same_bits(held.members[0].J, plain.members[0].J));
}

TEST(RealTime, FailEndsWithDeadlineMissedAtTheFirstDelayedStep) {
  Scenario s = scenario("paper_r10_affine_10ms.yaml", kDomainBase + 2, 2.0);
  s.episode.pacing.deadline_ns = kDeadlineNs;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  s.episode.pacing.on_miss = OnMiss::fail;
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult d = distributed(s, delayed("10,20"));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(d.out.members.size(), 1u);
  EXPECT_EQ(d.out.members[0].status, Status::deadline_missed);
  std::printf("fail: %s (%.2f s)\n", d.out.members[0].reason.c_str(), wall);
  ASSERT_TRUE(d.out.timing);
  ASSERT_EQ(d.out.timing->miss_steps.size(), 1u);
  const std::int64_t k = d.out.timing->miss_steps[0];
  EXPECT_NE(d.out.members[0].reason.find("step " + std::to_string(k) + ":"), std::string::npos)
      << d.out.members[0].reason;
  EXPECT_LE(k, 10);  // the first delayed step, unless this loaded machine missed one before
  if (k == 10) {
    EXPECT_GE(d.out.timing->miss_lateness_ns[0], kLateMin);
    EXPECT_LT(d.out.timing->miss_lateness_ns[0], kLateMax);
  }
  EXPECT_TRUE(d.out.timing->deadline_failed);
  EXPECT_LT(wall, 10.0);  // ended at step 10 (0.1 s), not after the 2 s episode and timeouts
}

TEST(RealTime, WatchdogAppliesTheSafeTorqueWhenTheControllerIsStopped) {
  Scenario s = scenario("paper_r10_affine_10ms.yaml", kDomainBase + 3, 20.0);
  s.episode.pacing.deadline_ns = kDeadlineNs;
  s.episode.pacing.watchdog_ns = 100'000'000;  // 10 steps
  s.episode.pacing.safe_torque = 0.25;
  std::atomic<int> ctl{0};
  LaunchOptions opt;
  opt.on_spawn = [&](const std::string& node, int pid) {
    if (node == "controller") ctl = pid;
  };
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(4000));
    if (ctl > 0) {
      kill(ctl, SIGSTOP);
      stopped = true;
      // long after the 0.1 s watchdog; lets the controller obey the launcher's stop
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      kill(ctl, SIGCONT);
    }
  });
  const RunResult d = distributed(s, opt);
  stopper.join();
  ASSERT_TRUE(stopped.load());
  ASSERT_EQ(d.out.members.size(), 1u);
  EXPECT_EQ(d.out.members[0].status, Status::deadline_missed) << d.out.members[0].reason;
  std::printf("watchdog: %s\n", d.out.members[0].reason.c_str());
  EXPECT_NE(d.out.members[0].reason.find("watchdog"), std::string::npos);
  ASSERT_TRUE(d.out.timing);
  const TimingSummary& t = *d.out.timing;
  EXPECT_TRUE(t.watchdog_fired);
  EXPECT_EQ(t.safe_torque, 0.25);
  EXPECT_GT(t.watchdog_step, 0);
  EXPECT_LT(t.watchdog_step, 2000);
  // hold mode: the steps between the last command and the watchdog were held misses
  EXPECT_GE(t.misses, 8u);
  EXPECT_GE(t.held_steps, 8u);
}

// issue 24: pacing.scheduling goes to the plant and the controller as flags; the plant's paced
// thread and both receive threads get it, and the summary says what was in force.
TEST(RealTime, FifoSchedulingIsInForceAndReportedInTheSummary) {
  if (geteuid() != 0) GTEST_SKIP() << "SCHED_FIFO needs root or CAP_SYS_NICE";
  Scenario s = scenario("paper_r10.yaml", kDomainBase + 4, 0.3);
  s.episode.pacing.deadline_ns = 900'000;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  s.episode.pacing.scheduling = {SchedPolicy::fifo, 20, {0}, true};
  s.episode.pacing.spin_ns = 20'000;
  const RunResult d = distributed(s);
  ASSERT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
  ASSERT_TRUE(d.out.timing);
  const TimingSummary& t = *d.out.timing;
  print_timing("fifo 20 on cpu 0", t);
  for (const SchedulingReport* r : {&t.scheduling, &t.controller_scheduling}) {
    EXPECT_TRUE(r->requested);
    EXPECT_TRUE(r->granted()) << r->warning;
    EXPECT_EQ(r->policy, SchedPolicy::fifo);
    EXPECT_EQ(r->priority, 20);
    EXPECT_EQ(r->cpus, std::vector<int>{0});
    EXPECT_TRUE(r->memory_locked);
  }
  EXPECT_EQ(t.spin_ns, 20'000);
  const auto j = timing_json(t);
  EXPECT_EQ(j["scheduling"]["policy"], "fifo");
  EXPECT_EQ(j["scheduling"]["priority"], 20);
  EXPECT_EQ(j["scheduling"]["granted"], true);
  EXPECT_TRUE(j["scheduling"]["warning"].is_null());
  EXPECT_EQ(j["controller_scheduling"]["policy"], "fifo");
}

TEST(RealTime, ARefusedRequestIsAWarningInTheSummaryNotASilentDowngrade) {
  // CPU 1000 exists on no machine here: the affinity is refused, the run goes on, and both
  // nodes say so.
  Scenario s = scenario("paper_r10.yaml", kDomainBase + 5, 0.3);
  s.episode.pacing.deadline_ns = 900'000;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  s.episode.pacing.scheduling.cpus = {1000};
  const RunResult d = distributed(s);
  ASSERT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
  ASSERT_TRUE(d.out.timing);
  for (const SchedulingReport* r :
       {&d.out.timing->scheduling, &d.out.timing->controller_scheduling}) {
    EXPECT_TRUE(r->requested);
    EXPECT_FALSE(r->granted());
    EXPECT_NE(r->warning.find("cpu [1000] not granted"), std::string::npos) << r->warning;
    EXPECT_FALSE(r->cpus.empty());
  }
  const auto j = timing_json(*d.out.timing);
  EXPECT_EQ(j["scheduling"]["granted"], false);
  EXPECT_TRUE(j["scheduling"]["warning"].is_string());
}

}  // namespace
