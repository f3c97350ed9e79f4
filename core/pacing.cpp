#include "fjr/core/pacing.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <sstream>

#include "fjr/core/realtime_start.hpp"

namespace fjr {

std::int64_t PacingSpec::period_ns(std::int64_t h_ns) const {
  // P = h / rtf, rounded to the nanosecond.
  return std::max<std::int64_t>(1, std::llround(static_cast<double>(h_ns) / rtf));
}

const char* to_string(OnMiss m) {
  return m == OnMiss::fail ? "fail" : "hold";
}

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void sleep_spin_until_ns(std::int64_t t_ns, std::int64_t spin_ns) {
  if (spin_ns <= 0) {
    sleep_until_ns(t_ns);
    return;
  }
  sleep_until_ns(t_ns - spin_ns);
  while (monotonic_now_ns() < t_ns) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
}

DeadlineMonitor::DeadlineMonitor(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps) {
  TimingSummary& s = summary_;
  s.realtime = p.mode == PacingMode::realtime;
  s.rtf_requested = p.rtf;
  s.period_ns = p.period_ns(h_ns);
  s.deadline_ns = p.deadline_ns;
  s.watchdog_ns = p.watchdog_or_default(h_ns);
  s.on_miss = p.on_miss;
  s.safe_torque = p.safe_torque;
  s.spin_ns = p.spin_ns;
  // stride = ceil(steps / kMaxSeriesPoints), at least 1
  s.series_stride = std::max<std::int64_t>(1, (steps + kMaxSeriesPoints - 1) / kMaxSeriesPoints);
  s.latency_series_ns.assign(
      static_cast<std::size_t>((steps + s.series_stride - 1) / s.series_stride), -1);
  lat_.reserve(static_cast<std::size_t>(steps));
  wake_.reserve(static_cast<std::size_t>(steps));
}

void DeadlineMonitor::series(std::int64_t k, std::int64_t latency_ns) {
  const auto i = static_cast<std::size_t>(k / summary_.series_stride);
  if (i < summary_.latency_series_ns.size())
    summary_.latency_series_ns[i] = std::max(summary_.latency_series_ns[i], latency_ns);
}

void DeadlineMonitor::on_time(std::int64_t k, std::int64_t latency_ns) {
  lat_.push_back(latency_ns);
  series(k, latency_ns);
}

void DeadlineMonitor::on_miss(std::int64_t k) {
  ++summary_.misses;
  missed_.push_back(k);
  miss_lat_.push_back(-1);
}

void DeadlineMonitor::on_late(std::int64_t k, std::int64_t latency_ns) {
  const auto it = std::lower_bound(missed_.begin(), missed_.end(), k);
  if (it == missed_.end() || *it != k) return;  // not a miss (a resend of an on-time command)
  auto& l = miss_lat_[static_cast<std::size_t>(it - missed_.begin())];
  if (l >= 0) return;  // counted already
  l = latency_ns;
  lat_.push_back(latency_ns);
  series(k, latency_ns);
}

void DeadlineMonitor::on_watchdog(std::int64_t k, double safe_torque) {
  summary_.watchdog_fired = true;
  summary_.watchdog_step = k;
  summary_.safe_torque = safe_torque;
}

const TimingSummary& DeadlineMonitor::finish(std::int64_t steps_paced, std::int64_t wall_ns) {
  TimingSummary& s = summary_;
  s.steps = steps_paced;
  s.wall_ns = wall_ns;
  // achieved rtf = simulated time / wall time = steps P rtf / wall
  s.rtf_achieved = wall_ns > 0
                       ? static_cast<double>(steps_paced) * static_cast<double>(s.period_ns) *
                             s.rtf_requested / static_cast<double>(wall_ns)
                       : 0.0;
  std::vector<std::int64_t> v = lat_;
  std::sort(v.begin(), v.end());
  s.latency_median_ns = quantile(v, 0.5);
  s.latency_p99_ns = quantile(v, 0.99);
  s.latency_p999_ns = quantile(v, 0.999);
  s.latency_max_ns = v.empty() ? 0 : v.back();
  std::vector<std::int64_t> w = wake_;
  std::sort(w.begin(), w.end());
  s.wake_median_ns = quantile(w, 0.5);
  s.wake_p99_ns = quantile(w, 0.99);
  s.wake_max_ns = w.empty() ? 0 : w.back();
  s.miss_steps.clear();
  s.miss_lateness_ns.clear();
  s.lateness_hist.fill(0);
  for (std::size_t i = 0; i < missed_.size(); ++i) {
    const std::int64_t late = miss_lat_[i] >= 0 ? miss_lat_[i] - s.deadline_ns : -1;
    if (s.miss_steps.size() < static_cast<std::size_t>(kMaxReportedMisses)) {
      s.miss_steps.push_back(missed_[i]);
      s.miss_lateness_ns.push_back(late);
    }
    if (late < 0) continue;
    std::size_t b = 0;
    while (b < kLatenessEdgesUs.size() && late >= kLatenessEdgesUs[b] * 1000) ++b;
    ++s.lateness_hist[b];
  }
  return s;
}

namespace {
std::string ms(std::int64_t ns) {
  std::ostringstream o;
  o.precision(3);
  o << static_cast<double>(ns) * 1e-6 << " ms";
  return o.str();
}
}  // namespace

LoopResult run_realtime_loop(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps,
                             const RealTimeHooks& hooks) {
  return run_realtime_loop(p, h_ns, steps, hooks, kDefaultStartTimeoutNs);
}

LoopResult run_realtime_loop(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps,
                             const RealTimeHooks& hooks, std::int64_t start_timeout_ns) {
  LoopResult res;
  DeadlineMonitor mon(p, h_ns, steps);
  Pacer pacer(p.period_ns(h_ns));
  const std::int64_t wd = p.watchdog_or_default(h_ns);
  std::vector<std::int64_t> sent(static_cast<std::size_t>(steps + 1), -1);
  auto late = [&](std::int64_t j, std::int64_t arrival) {
    if (j >= 0 && j < steps && sent[static_cast<std::size_t>(j)] >= 0)
      mon.on_late(j, arrival - sent[static_cast<std::size_t>(j)]);
  };
  std::int64_t t0 = monotonic_now_ns();
  std::int64_t last_cmd = t0;  // the watchdog counts from the start
  bool have_prev = false;
  std::size_t fh = 0;
  auto end = [&](LoopEnd e, std::int64_t k, std::string reason) {
    res.end = e;
    res.step = k;
    res.reason = std::move(reason);
    res.timing = mon.finish(k + 1, monotonic_now_ns() - t0);
    return res;
  };
  auto watchdog = [&](std::int64_t k) {
    mon.on_watchdog(k, p.safe_torque);
    hooks.apply(k, Applied::safe);
    std::ostringstream o;
    o << "watchdog: no ControlCommand for " << ms(monotonic_now_ns() - last_cmd) << " (watchdog "
      << ms(wd) << ") at step " << k << "; safe torque " << p.safe_torque << " N m applied";
    return end(LoopEnd::watchdog, k, o.str());
  };
  if (steps > 0) {  // step 0: wait for the first command, then start the clock
    sent[0] = t0;
    hooks.send_state(0);
    const std::int64_t arr = hooks.wait_command(0, t0 + start_timeout_ns, late);
    if (arr < 0) {
      mon.on_watchdog(0, p.safe_torque);
      hooks.apply(0, Applied::safe);
      return end(LoopEnd::watchdog, 0,
                 "watchdog: no ControlCommand(0) within " + ms(start_timeout_ns) +
                     " of PlantState(0); safe torque applied");
    }
    mon.on_start(arr - t0);
    hooks.apply(0, Applied::fresh);
    have_prev = true;
    t0 = std::max(arr, t0);
    last_cmd = t0;
  }
  pacer.start(t0);
  for (std::int64_t k = 1; k < steps; ++k) {
    if (hooks.stopped && hooks.stopped()) return end(LoopEnd::stopped, k, "stopped");
    pacer.sleep_until_step(k, p.spin_ns);
    const std::int64_t s = monotonic_now_ns();
    mon.on_wake(s - pacer.step_start(k));
    sent[static_cast<std::size_t>(k)] = s;
    hooks.send_state(k);
    const std::int64_t dl = s + p.deadline_ns;
    std::int64_t arr = hooks.wait_command(k, std::min(dl, last_cmd + wd), late);
    if (arr >= 0) last_cmd = std::max(last_cmd, arr);
    bool forced = false;
    while (fh < hooks.forced_holds.size() && hooks.forced_holds[fh] <= k)
      forced = hooks.forced_holds[fh++] == k || forced;
    if (arr >= 0 && arr <= dl) {
      mon.on_time(k, arr - s);
      if (forced && have_prev) {
        mon.on_held(k);
        hooks.apply(k, Applied::previous);
      } else {
        hooks.apply(k, Applied::fresh);
        have_prev = true;
      }
      continue;
    }
    if (arr < 0 && monotonic_now_ns() >= last_cmd + wd) return watchdog(k);
    mon.on_miss(k);
    if (arr >= 0) mon.on_late(k, arr - s);
    if (p.on_miss == OnMiss::fail) {
      if (arr < 0) {  // wait for it (up to the watchdog) to say how late it was
        arr = hooks.wait_command(k, last_cmd + wd, late);
        if (arr < 0) return watchdog(k);
        last_cmd = std::max(last_cmd, arr);
        mon.on_late(k, arr - s);
      }
      mon.on_deadline_fail();
      std::ostringstream o;
      o << "deadline missed at step " << k << ": ControlCommand(" << k << ") arrived "
        << ms(arr - dl) << " late (" << ms(arr - s) << " after PlantState(" << k << "), deadline "
        << ms(p.deadline_ns) << ")";
      return end(LoopEnd::deadline_missed, k, o.str());
    }
    mon.on_held(k);
    hooks.apply(k, have_prev ? Applied::previous : Applied::safe);
  }
  pacer.sleep_until_step(steps, p.spin_ns);
  hooks.send_state(steps);
  res.timing = mon.finish(steps, monotonic_now_ns() - t0);
  return res;
}

}  // namespace fjr
