#pragma once
// Real-time pacing of the sampled loop (scenario key `pacing`, `fjr run --realtime`). No DDS in
// here: the plant node (lane/plant_node.cpp) and the in-process runner (runtime/runners.cpp)
// drive the same RealTimeLoop, so deadlines, holds, the watchdog and the statistics are
// computed by one piece of code.
//
// The plant owns the clock: step k starts at t_0 + k h / rtf on CLOCK_MONOTONIC (absolute
// sleeps, so errors never accumulate). At the start of step k the plant sends PlantState(k);
// ControlCommand(k) must arrive within `deadline` of it. A miss either holds the previous
// command over [t_k, t_k+1] (on_miss hold) or ends the episode (on_miss fail). No command at
// all for `watchdog` seconds: the plant applies the safe torque and the episode fails.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fjr/core/scheduling.hpp"

namespace fjr {

enum class PacingMode : std::uint8_t { lockstep = 0, realtime = 1 };
enum class OnMiss : std::uint8_t { hold = 0, fail = 1 };

struct PacingSpec {
  PacingMode mode = PacingMode::lockstep;
  double rtf = 1.0;                    // real-time factor: simulated seconds per wall second
  std::int64_t deadline_ns = 500'000;  // command due this long after its state was sent
  OnMiss on_miss = OnMiss::hold;
  std::int64_t watchdog_ns = 0;  // no command for this long: safe torque, fail; 0 = 10 h
  double safe_torque = 0.0;      // [N m], applied as a zero-order hold when the watchdog fires
  // Where the paced threads run (scheduling.hpp). Not on the wire: the launcher passes it to
  // the nodes as flags (--sched-*, --lock-memory, --spin-us).
  SchedulingSpec scheduling;
  std::int64_t spin_ns = 0;  // sleep until this long before each step's start, then spin
  bool operator==(const PacingSpec&) const = default;

  // Wall-clock period of one step: h / rtf [ns].
  std::int64_t period_ns(std::int64_t h_ns) const;
  std::int64_t watchdog_or_default(std::int64_t h_ns) const {
    return watchdog_ns > 0 ? watchdog_ns : 10 * h_ns;
  }
};

const char* to_string(OnMiss m);

std::int64_t monotonic_now_ns();  // CLOCK_MONOTONIC
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until t_ns (restarted after signals).
void sleep_until_ns(std::int64_t t_ns);
// sleep_until_ns(t_ns - spin_ns), then busy-waits on CLOCK_MONOTONIC until t_ns.
void sleep_spin_until_ns(std::int64_t t_ns, std::int64_t spin_ns);

// Absolute step clock: step k starts at t0 + k * period.
class Pacer {
 public:
  explicit Pacer(std::int64_t period_ns) : period_(period_ns) {}
  void start(std::int64_t t0_ns) { t0_ = t0_ns; }
  std::int64_t t0() const { return t0_; }
  std::int64_t period() const { return period_; }
  std::int64_t step_start(std::int64_t k) const { return t0_ + k * period_; }
  void sleep_until_step(std::int64_t k, std::int64_t spin_ns = 0) const {
    sleep_spin_until_ns(step_start(k), spin_ns);
  }

 private:
  std::int64_t period_;
  std::int64_t t0_ = 0;
};

// Nearest-rank quantile of sorted values: v[ceil(q n) - 1] (0 when v is empty). The one
// quantile of fjr (latencies here, the controller's step times, the lanes' time per step).
template <class T>
T quantile(const std::vector<T>& sorted, double q) {
  if (sorted.empty()) return T{};
  auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  r = std::clamp<std::size_t>(r, 1, sorted.size());
  return sorted[r - 1];
}

// Upper edges of the lateness histogram [us]; the last bin is everything above.
inline constexpr std::array<std::int64_t, 11> kLatenessEdgesUs = {
    10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 100000};
inline constexpr int kLatenessBins = static_cast<int>(kLatenessEdgesUs.size()) + 1;
inline constexpr int kMaxReportedMisses = 64;  // steps (and lateness) listed in the summary
inline constexpr int kMaxSeriesPoints = 2000;  // latency over time: max per stride of steps

// What a paced episode reports (summary.json `timing`, latency.csv).
struct TimingSummary {
  bool realtime = false;
  double rtf_requested = 0.0, rtf_achieved = 0.0;
  std::int64_t period_ns = 0, deadline_ns = 0, watchdog_ns = 0;
  OnMiss on_miss = OnMiss::hold;
  std::int64_t steps = 0;    // steps paced (commands awaited)
  std::int64_t wall_ns = 0;  // t_0 to the start of the last step reached
  // Latency: PlantState(k) sent to ControlCommand(k) received, measured by the plant, over the
  // commands of steps 1.. that arrived (step 0 only in the series).
  std::int64_t latency_median_ns = 0, latency_p99_ns = 0, latency_p999_ns = 0, latency_max_ns = 0;
  std::uint64_t misses = 0;                    // steps whose command was late or never came
  std::vector<std::int64_t> miss_steps;        // the first kMaxReportedMisses
  std::vector<std::int64_t> miss_lateness_ns;  // arrival - (sent + deadline); -1: never arrived
  std::array<std::uint64_t, kLatenessBins> lateness_hist{};  // over misses whose command came
  std::uint64_t held_steps = 0;  // steps over which the previous command was applied
  bool watchdog_fired = false;
  std::int64_t watchdog_step = -1;
  double safe_torque = 0.0;
  bool deadline_failed = false;                 // on_miss fail ended the episode at miss_steps[0]
  std::int64_t series_stride = 1;               // steps per entry of latency_series_ns
  std::vector<std::int64_t> latency_series_ns;  // max latency per stride; -1: no command
  // Wake-up lateness of the paced thread: PlantState(k) sent - t_0 - k period (k >= 1).
  std::int64_t spin_ns = 0;
  std::int64_t wake_median_ns = 0, wake_p99_ns = 0, wake_max_ns = 0;
  // What was in force (scheduling.hpp): the plant's paced thread, and the controller's thread
  // that answered PlantState (its requested flag false when the controller did not say).
  SchedulingReport scheduling;
  SchedulingReport controller_scheduling;
  bool lockstep_identical() const { return misses == 0 && held_steps == 0 && !watchdog_fired; }
};

// Collects latencies and misses; finish() computes the summary.
class DeadlineMonitor {
 public:
  DeadlineMonitor(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps);
  void on_time(std::int64_t k, std::int64_t latency_ns);
  // ControlCommand(0): step 0 synchronises (no deadline; the controller may first wait for the
  // reference), so its latency goes to the series (latency.csv) but not the statistics.
  void on_start(std::int64_t latency_ns) { series(0, latency_ns); }
  void on_miss(std::int64_t k);
  // ControlCommand(k) of a missed step arrived after all, `latency_ns` after its state.
  void on_late(std::int64_t k, std::int64_t latency_ns);
  void on_held(std::int64_t) { ++summary_.held_steps; }
  void on_watchdog(std::int64_t k, double safe_torque);
  void on_deadline_fail() { summary_.deadline_failed = true; }
  void on_wake(std::int64_t late_ns) { wake_.push_back(late_ns); }
  const TimingSummary& finish(std::int64_t steps_paced, std::int64_t wall_ns);
  const TimingSummary& summary() const { return summary_; }

 private:
  void series(std::int64_t k, std::int64_t latency_ns);
  TimingSummary summary_;
  std::vector<std::int64_t> lat_;
  std::vector<std::int64_t> wake_;
  std::vector<std::int64_t> missed_;    // every missed step, to match late arrivals
  std::vector<std::int64_t> miss_lat_;  // its latency once it arrived, else -1
};

// What the loop applies over [t_k, t_k+1].
enum class Applied : std::uint8_t { fresh, previous, safe };

struct RealTimeHooks {
  // Sends PlantState(k) (k = steps: the last state; no command follows).
  std::function<void(std::int64_t k)> send_state;
  // Waits for ControlCommand(k) until `until_ns` (CLOCK_MONOTONIC); returns when it arrived
  // (possibly after until_ns, if the caller could only tell later) or -1. Late commands of
  // earlier steps that came meanwhile are passed to `late` (step, arrival).
  std::function<std::int64_t(std::int64_t k, std::int64_t until_ns,
                             const std::function<void(std::int64_t, std::int64_t)>& late)>
      wait_command;
  // Integrates [t_k, t_k+1] with the command the loop chose.
  std::function<void(std::int64_t k, Applied a)> apply;
  std::function<bool()> stopped;  // abort requested
  // Test hook: hold the previous command at these steps as if they were missed (sorted).
  std::vector<std::int64_t> forced_holds;
};

enum class LoopEnd : std::uint8_t { done, deadline_missed, watchdog, stopped };

struct LoopResult {
  LoopEnd end = LoopEnd::done;
  std::int64_t step = -1;  // the step that ended it
  std::string reason;      // one line for deadline_missed / watchdog
  TimingSummary timing;
};

// Runs steps 0..steps-1 paced, then sends PlantState(steps).
LoopResult run_realtime_loop(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps,
                             const RealTimeHooks& hooks);

}  // namespace fjr
