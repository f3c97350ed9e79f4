// Real-time pacing (core/fjr/core/pacing.hpp): the absolute step clock does not drift, the deadline
// monitor's statistics, the paced loop's hold / fail / watchdog decisions with scripted command
// arrivals, and the in-process runner paced and with the hold hook.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "../support/scenario_errors.hpp"
#include "fjr/config/overrides.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/core/command_hold.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/pacing.hpp"
#include "fjr/core/realtime_start.hpp"
#include "fjr/core/scheduling.hpp"
#include "fjr/runtime/output.hpp"
#include "fjr/runtime/runners.hpp"

namespace {

using namespace fjr;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(Pacer, AbsoluteSleepsDoNotAccumulateDelay) {
  // 300 steps of 1 ms on the absolute clock against the same with a relative 1 ms sleep per
  // step (the baseline, in the same process): the relative one ends late by the sum of every
  // wake-up's delay, the absolute one by the last wake-up's only.
  constexpr int kSteps = 300;
  Pacer p(1'000'000);
  p.start(monotonic_now_ns());
  for (int k = 0; k <= kSteps; ++k) p.sleep_until_step(k);
  const std::int64_t late_abs = monotonic_now_ns() - p.step_start(kSteps);
  const std::int64_t t0 = monotonic_now_ns();
  for (int k = 0; k < kSteps; ++k) sleep_until_ns(monotonic_now_ns() + 1'000'000);
  const std::int64_t late_rel = monotonic_now_ns() - t0 - kSteps * 1'000'000LL;
  std::printf("absolute clock %.3f ms late after %d steps; relative sleeps %.3f ms late\n",
              static_cast<double>(late_abs) * 1e-6, kSteps, static_cast<double>(late_rel) * 1e-6);
  EXPECT_GE(late_abs, 0);
  EXPECT_LT(late_abs, late_rel);
  EXPECT_EQ(p.step_start(kSteps) - p.t0(), kSteps * 1'000'000LL);
}

TEST(PacingSpec, PeriodIsHOverRtfAndWatchdogDefaultsToTenSteps) {
  PacingSpec s;
  s.rtf = 2.0;
  EXPECT_EQ(s.period_ns(1'000'000), 500'000);
  EXPECT_EQ(s.watchdog_or_default(1'000'000), 10'000'000);
  s.watchdog_ns = 3'000'000;
  EXPECT_EQ(s.watchdog_or_default(1'000'000), 3'000'000);
}

TEST(DeadlineMonitor, QuantilesMissesLatenessAndSeries) {
  PacingSpec p;
  p.mode = PacingMode::realtime;
  p.deadline_ns = 500'000;
  DeadlineMonitor m(p, 1'000'000, 1000);
  for (int k = 0; k < 1000; ++k) {
    if (k == 10 || k == 20 || k == 30) {
      m.on_miss(k);
      continue;
    }
    m.on_time(k, 1000 * (k % 100 + 1));  // 1..100 us
  }
  m.on_late(10, 800'000);  // 300 us late
  m.on_late(20, 560'000);  // 60 us late
  m.on_late(10, 900'000);  // counted once
  m.on_late(11, 900'000);  // not a miss: ignored
  const TimingSummary& s = m.finish(1000, 1'000'000'000);
  EXPECT_EQ(s.misses, 3u);
  EXPECT_EQ(s.miss_steps, (std::vector<std::int64_t>{10, 20, 30}));
  EXPECT_EQ(s.miss_lateness_ns, (std::vector<std::int64_t>{300'000, 60'000, -1}));
  // 300 us falls below 500 us (bin 5), 60 us below 100 us (bin 3)
  EXPECT_EQ(s.lateness_hist[5], 1u);
  EXPECT_EQ(s.lateness_hist[3], 1u);
  std::uint64_t total = 0;
  for (auto c : s.lateness_hist) total += c;
  EXPECT_EQ(total, 2u);
  EXPECT_EQ(s.latency_max_ns, 800'000);
  EXPECT_GE(s.latency_median_ns, 49'000);
  EXPECT_LE(s.latency_median_ns, 52'000);
  EXPECT_EQ(s.latency_p99_ns, 100'000);
  EXPECT_EQ(s.series_stride, 1);
  ASSERT_EQ(s.latency_series_ns.size(), 1000u);
  EXPECT_EQ(s.latency_series_ns[30], -1);
  EXPECT_EQ(s.latency_series_ns[10], 800'000);
  EXPECT_FALSE(s.lockstep_identical());
  DeadlineMonitor big(p, 1'000'000, 7000);
  EXPECT_EQ(big.finish(0, 0).series_stride, 4);  // ceil(7000 / 2000)
}

TEST(CommandHold, PreviousKeepsTheLastAppliedAndSafeIsAConstantTorque) {
  CommandHold h;
  CommandData a;
  a.members.resize(2);
  a.members[0].u = 1.5;
  a.members[0].K = {1, 2, 3, 4};
  EXPECT_EQ(h.choose(Applied::fresh, &a, 2, 0.3).members[0].u, 1.5);
  CommandData b = a;
  b.members[0].u = 9.0;
  EXPECT_EQ(h.choose(Applied::previous, &b, 2, 0.3).members[0].u, 1.5);
  const CommandData& s = h.choose(Applied::safe, &b, 2, 0.3);
  for (const auto& m : s.members) {
    EXPECT_EQ(m.u, 0.3);
    EXPECT_EQ(m.K, (Vec4{0, 0, 0, 0}));
    EXPECT_EQ(m.g, 0.0);
  }
}

// A scripted controller: ControlCommand(k) arrives `lat(k)` ns after the wait starts
// (reported without waiting), or never (-1, after sleeping until the bound).
struct Script {
  std::function<std::int64_t(std::int64_t)> lat;
  std::vector<std::pair<std::int64_t, Applied>> applied;
  std::vector<std::int64_t> sent;
  RealTimeHooks hooks() {
    RealTimeHooks h;
    h.send_state = [this](std::int64_t k) { sent.push_back(k); };
    h.wait_command = [this](std::int64_t k, std::int64_t until,
                            const std::function<void(std::int64_t, std::int64_t)>&) {
      const std::int64_t l = lat(k);
      if (l < 0) {
        sleep_until_ns(until);
        return std::int64_t{-1};
      }
      return monotonic_now_ns() + l;
    };
    h.apply = [this](std::int64_t k, Applied a) { applied.emplace_back(k, a); };
    return h;
  }
};

PacingSpec rt(OnMiss on_miss) {
  PacingSpec p;
  p.mode = PacingMode::realtime;
  p.deadline_ns = 500'000;
  p.on_miss = on_miss;
  return p;
}

TEST(RealTimeLoop, HoldAppliesThePreviousCommandExactlyAtTheLateSteps) {
  Script sc;
  const std::set<std::int64_t> late{5, 9};
  sc.lat = [&](std::int64_t k) -> std::int64_t { return late.count(k) ? 800'000 : 10'000; };
  const LoopResult r = run_realtime_loop(rt(OnMiss::hold), 1'000'000, 20, sc.hooks());
  EXPECT_EQ(r.end, LoopEnd::done);
  ASSERT_EQ(sc.applied.size(), 20u);
  for (const auto& [k, a] : sc.applied)
    EXPECT_EQ(a, late.count(k) ? Applied::previous : Applied::fresh) << "step " << k;
  EXPECT_EQ(sc.sent.back(), 20);  // PlantState(N) closes the episode
  EXPECT_EQ(r.timing.misses, 2u);
  EXPECT_EQ(r.timing.miss_steps, (std::vector<std::int64_t>{5, 9}));
  for (auto l : r.timing.miss_lateness_ns) {
    EXPECT_GE(l, 300'000);
    EXPECT_LT(l, 300'000 + 2'000'000);
  }
  EXPECT_EQ(r.timing.held_steps, 2u);
  EXPECT_GE(r.timing.wall_ns, 20'000'000);
}

TEST(RealTimeLoop, FailEndsAtTheFirstLateStepNamingItAndTheLateness) {
  Script sc;
  sc.lat = [](std::int64_t k) -> std::int64_t { return k == 7 || k == 12 ? 900'000 : 10'000; };
  const LoopResult r = run_realtime_loop(rt(OnMiss::fail), 1'000'000, 20, sc.hooks());
  EXPECT_EQ(r.end, LoopEnd::deadline_missed);
  EXPECT_EQ(r.step, 7);
  EXPECT_NE(r.reason.find("step 7"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("late"), std::string::npos) << r.reason;
  EXPECT_EQ(sc.applied.size(), 7u);  // steps 0..6 only
  ASSERT_EQ(r.timing.miss_steps.size(), 1u);
  EXPECT_GE(r.timing.miss_lateness_ns[0], 400'000);
  EXPECT_TRUE(r.timing.deadline_failed);
}

TEST(RealTimeLoop, WatchdogAppliesTheSafeTorqueAfterTenSilentSteps) {
  Script sc;
  sc.lat = [](std::int64_t k) -> std::int64_t { return k < 3 ? 10'000 : -1; };
  PacingSpec p = rt(OnMiss::hold);
  p.deadline_ns = 5'000'000;
  p.safe_torque = 0.25;
  const LoopResult r = run_realtime_loop(p, 10'000'000, 40, sc.hooks());  // watchdog 100 ms
  EXPECT_EQ(r.end, LoopEnd::watchdog);
  // the last command came at ~20 ms: the watchdog ends step 12 (earlier only if a wake-up of
  // this loaded machine came more than 5 ms late)
  EXPECT_GE(r.step, 8);
  EXPECT_LE(r.step, 12);
  EXPECT_TRUE(r.timing.watchdog_fired);
  EXPECT_EQ(r.timing.watchdog_step, r.step);
  EXPECT_EQ(r.timing.safe_torque, 0.25);
  ASSERT_FALSE(sc.applied.empty());
  EXPECT_EQ(sc.applied.back(), std::make_pair(r.step, Applied::safe));
  EXPECT_EQ(r.timing.misses, static_cast<std::uint64_t>(r.step - 3));
  EXPECT_NE(r.reason.find("watchdog"), std::string::npos);
}

TEST(RealTimeLoop, NoFirstCommandEndsTheEpisodeAtStepZero) {
  Script sc;
  sc.lat = [](std::int64_t) -> std::int64_t { return -1; };
  const LoopResult r = run_realtime_loop(rt(OnMiss::hold), 1'000'000, 40, sc.hooks(), 20'000'000);
  EXPECT_EQ(r.end, LoopEnd::watchdog);
  EXPECT_EQ(r.step, 0);
  ASSERT_EQ(sc.applied.size(), 1u);
  EXPECT_EQ(sc.applied[0].second, Applied::safe);
}

Scenario short_paper(double T_s) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  s.episode.steps = static_cast<std::int64_t>(T_s * 1e9) / s.episode.h_ns;
  return s;
}

TEST(InProcessRealTime, PacedRunHasTheLockStepBitsAndTakesItsTime) {
  Scenario s = short_paper(0.3);
  const EpisodeOutcome lock = run_in_process(s.episode);
  s.episode.pacing.mode = PacingMode::realtime;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  const EpisodeOutcome paced = run_in_process(s.episode);
  ASSERT_TRUE(paced.timing);
  ASSERT_EQ(paced.members[0].status, Status::ok) << paced.members[0].reason;
  if (paced.timing->misses == 0) {
    EXPECT_TRUE(same_bits(paced.members[0].J, lock.members[0].J));
  } else {  // this loaded machine paused the process: the same bits as holding those steps
    s.episode.pacing = PacingSpec{};
    const EpisodeOutcome held = run_in_process(s.episode, {}, {0}, 1, paced.timing->miss_steps);
    EXPECT_TRUE(same_bits(paced.members[0].J, held.members[0].J));
  }
  EXPECT_GE(paced.timing->wall_ns, 300'000'000);
  EXPECT_LT(paced.timing->wall_ns, 330'000'000);
  EXPECT_NEAR(paced.timing->rtf_achieved, 1.0, 0.1);
}

TEST(InProcessRealTime, RtfFourRunsFourTimesFaster) {
  Scenario s = short_paper(0.4);
  s.episode.pacing.mode = PacingMode::realtime;
  s.episode.pacing.rtf = 4.0;
  s.episode.pacing.deadline_ns = 200'000;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  const EpisodeOutcome paced = run_in_process(s.episode);
  ASSERT_TRUE(paced.timing);
  EXPECT_GE(paced.timing->wall_ns, 100'000'000);
  EXPECT_LT(paced.timing->wall_ns, 130'000'000);  // rtf 1 would take 400 ms
}

TEST(InProcessRealTime, HoldHookGivesTheSameBitsPacedAndLockStep) {
  Scenario s = short_paper(0.3);
  const std::vector<std::int64_t> holds{40, 41, 150};
  const EpisodeOutcome plain = run_in_process(s.episode);
  const EpisodeOutcome lock = run_in_process(s.episode, {}, {0}, 1, holds);
  EXPECT_FALSE(same_bits(lock.members[0].J, plain.members[0].J));  // the hook does something
  s.episode.pacing.mode = PacingMode::realtime;
  s.episode.pacing.watchdog_ns = 1'000'000'000;
  const EpisodeOutcome paced = run_in_process(s.episode, {}, {0}, 1, holds);
  ASSERT_TRUE(paced.timing);
  EXPECT_FALSE(paced.timing->lockstep_identical());
  if (paced.timing->misses == 0) {
    EXPECT_EQ(paced.timing->held_steps, 3u);
    EXPECT_TRUE(same_bits(paced.members[0].J, lock.members[0].J));
  } else {  // natural misses of a loaded machine are held too
    std::set<std::int64_t> all(holds.begin(), holds.end());
    all.insert(paced.timing->miss_steps.begin(), paced.timing->miss_steps.end());
    s.episode.pacing = PacingSpec{};
    const EpisodeOutcome both =
        run_in_process(s.episode, {}, {0}, 1, std::vector<std::int64_t>(all.begin(), all.end()));
    EXPECT_TRUE(same_bits(paced.members[0].J, both.members[0].J));
  }
}

const char* kBase = "T: 1\nh: 0.001\n";

using fjr::testing::error_of;

TEST(PacingScenario, ParsesValidatesAndRoundTripsThroughTheResolvedFile) {
  const Scenario s =
      parse_scenario(std::string(kBase) +
                         "pacing: {mode: realtime, rtf: 0.5, deadline: 0.0008, on_miss: fail, "
                         "watchdog: 0.05, safe_torque: -0.1}\n",
                     "s.yaml");
  const PacingSpec& p = s.episode.pacing;
  EXPECT_EQ(p.mode, PacingMode::realtime);
  EXPECT_EQ(p.rtf, 0.5);
  EXPECT_EQ(p.deadline_ns, 800'000);
  EXPECT_EQ(p.on_miss, OnMiss::fail);
  EXPECT_EQ(p.watchdog_ns, 50'000'000);
  EXPECT_EQ(p.safe_torque, -0.1);
  EXPECT_EQ(parse_scenario(resolved_yaml(s), "r.yaml").episode, s.episode);
  const Scenario d = parse_scenario(kBase, "s.yaml");
  EXPECT_EQ(d.episode.pacing, PacingSpec{});
  EXPECT_EQ(parse_scenario(resolved_yaml(d), "r.yaml").episode, d.episode);
}

TEST(PacingScenario, BadValuesNameTheKey) {
  const std::string b = kBase;
  EXPECT_NE(error_of(b + "pacing: {mode: fast}\n").find("pacing.mode"), std::string::npos);
  EXPECT_NE(error_of(b + "pacing: {on_miss: skip}\n").find("pacing.on_miss"), std::string::npos);
  EXPECT_NE(error_of(b + "pacing: {rtf: 0}\n").find("pacing.rtf"), std::string::npos);
  EXPECT_NE(error_of(b + "pacing: {mode: realtime, deadline: 0.002}\n").find("pacing.deadline"),
            std::string::npos);  // longer than the 1 ms step of a paced run
  EXPECT_EQ(error_of(b + "pacing: {deadline: 0.002}\n"), "");  // lock-step: no wall clock to miss
  EXPECT_NE(error_of(b + "pacing: {deadline: 0}\n").find("pacing.deadline"), std::string::npos);
  EXPECT_NE(error_of(b + "pacing: {watchdog: 0.0001}\n").find("pacing.watchdog"),
            std::string::npos);  // shorter than the deadline
  EXPECT_NE(error_of(b + "pacing: {tempo: 1}\n").find("tempo"), std::string::npos);
  Scenario s = parse_scenario(kBase, "s.yaml");
  Overrides o;
  o.realtime_rtf = 2.0;
  apply_overrides(s, o);
  EXPECT_EQ(s.episode.pacing.mode, PacingMode::realtime);
  EXPECT_EQ(s.episode.pacing.rtf, 2.0);
  o.realtime_rtf = -1.0;
  EXPECT_THROW(apply_overrides(s, o), InputError);
}

TEST(PacingOutput, DeadlineMissedHasExitCodeFiveAndTheSummaryHasTiming) {
  EXPECT_EQ(exit_code::of(Status::deadline_missed), 5);
  EXPECT_STREQ(to_string(Status::deadline_missed), "deadline_missed");
  std::vector<MemberResult> r(2);
  r[1].status = Status::deadline_missed;
  EXPECT_EQ(overall_status(r), Status::deadline_missed);
  PacingSpec p;
  p.mode = PacingMode::realtime;
  DeadlineMonitor m(p, 1'000'000, 10);
  for (int k = 0; k < 10; ++k) m.on_time(k, 100'000);
  const auto j = timing_json(m.finish(10, 10'000'000));
  EXPECT_EQ(j["latency_us"]["median"], 100.0);
  EXPECT_EQ(j["misses"], 0);
  EXPECT_EQ(j["lockstep_identical"], true);
  EXPECT_EQ(j["deadline_us"], 500.0);
}

// One nearest-rank quantile for every series (latencies in ns, the lanes' time per step in µs):
// lane_watch.cpp had its own copy for doubles.
TEST(Pacing, OneQuantileForIntegersAndDoubles) {
  const std::vector<std::int64_t> ns{10, 20, 30, 40};
  EXPECT_EQ(quantile(ns, 0.5), 20);
  EXPECT_EQ(quantile(ns, 0.99), 40);
  EXPECT_EQ(quantile(ns, 0.0), 10);
  EXPECT_EQ(quantile(std::vector<std::int64_t>{}, 0.5), 0);
  const std::vector<double> us{0.5, 1.5, 2.5};
  EXPECT_EQ(quantile(us, 0.5), 1.5);
  EXPECT_EQ(quantile(us, 0.99), 2.5);
  EXPECT_EQ(quantile(std::vector<double>{}, 0.5), 0.0);
}

}  // namespace

// ---- issue 24: scheduling of the paced thread (core/fjr/core/scheduling.hpp)

namespace {

// Runs f in a forked child and returns its exit code (the child may change its own credentials
// and scheduling without touching this test process).
int in_child(const std::function<int()>& f) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) _exit(f());
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 100;
}

}  // namespace

TEST(Scheduling, RequestsAreValidated) {
  EXPECT_EQ(fjr::scheduling_problem({}), "");
  EXPECT_EQ(fjr::scheduling_problem({fjr::SchedPolicy::fifo, 80, {0}, true}), "");
  EXPECT_NE(fjr::scheduling_problem({fjr::SchedPolicy::fifo, 0, {}, false}).find("priority"),
            std::string::npos);
  EXPECT_NE(fjr::scheduling_problem({fjr::SchedPolicy::other, 3, {}, false}).find("priority"),
            std::string::npos);
  EXPECT_NE(fjr::scheduling_problem({fjr::SchedPolicy::rr, 10, {1024}, false}).find("cpu"),
            std::string::npos);
}

TEST(Scheduling, AnImpossibleCpuIsRefusedWithAWarningAndTheThreadKeepsItsPlace) {
  const int rc = in_child([] {
    const fjr::SchedulingReport before = fjr::current_scheduling();
    const fjr::SchedulingReport r =
        fjr::apply_scheduling({fjr::SchedPolicy::other, 0, {1000}, false});
    if (r.granted()) return 1;
    if (r.warning.find("cpu [1000] not granted") == std::string::npos) return 2;
    if (r.cpus != before.cpus) return 3;
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

TEST(Scheduling, FifoWithoutThePrivilegeIsRefusedNeverSilentlyDowngraded) {
  // The child gives up what would grant SCHED_FIFO: RLIMIT_RTPRIO 0 and, when root, its
  // identity (nobody has no CAP_SYS_NICE).
  const int rc = in_child([] {
    rlimit rl{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &rl) != 0) return 10;
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return 11;
    const fjr::SchedulingReport r = fjr::apply_scheduling({fjr::SchedPolicy::fifo, 10, {}, false});
    if (r.granted()) return 1;
    if (r.warning.find("policy fifo priority 10 not granted") == std::string::npos) return 2;
    if (r.policy != fjr::SchedPolicy::other || !r.requested) return 3;
    if (r.policy_requested != fjr::SchedPolicy::fifo || r.priority_requested != 10) return 4;
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

TEST(Scheduling, FifoIsGrantedToAPrivilegedThreadAndReadBack) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root or CAP_SYS_NICE";
  const int rc = in_child([] {
    const fjr::SchedulingReport r = fjr::apply_scheduling({fjr::SchedPolicy::fifo, 10, {0}, true});
    if (!r.granted()) return 1;
    if (r.policy != fjr::SchedPolicy::fifo || r.priority != 10) return 2;
    if (r.cpus != std::vector<int>{0}) return 3;
    if (!r.memory_locked) return 4;
    return 0;
  });
  EXPECT_EQ(rc, 0);
}

TEST(Scheduling, TheInProcessRunnerPutsTheCallersSchedulingBack) {
  const fjr::SchedulingReport before = fjr::current_scheduling();
  {
    const fjr::ScopedScheduling s({fjr::SchedPolicy::other, 0, {1000}, false});
    EXPECT_FALSE(s.report().granted());
  }
  const fjr::SchedulingReport after = fjr::current_scheduling();
  EXPECT_EQ(after.policy, before.policy);
  EXPECT_EQ(after.cpus, before.cpus);
}
