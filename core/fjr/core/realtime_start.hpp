#pragma once
// Step 0 of a paced episode (pacing.hpp, run_realtime_loop) synchronises the loop: the plant
// sends PlantState(0) and waits up to start_timeout_ns for ControlCommand(0) (the controller
// may first need the reference's first chunk), without a deadline; the clock t_0 starts when it
// arrives, and step k >= 1 starts at t_0 + k h / rtf. No ControlCommand(0) in time: the safe
// torque is applied and the episode ends like a watchdog failure.
#include <cstdint>

#include "fjr/core/pacing.hpp"

namespace fjr {

inline constexpr std::int64_t kDefaultStartTimeoutNs = 10'000'000'000;

LoopResult run_realtime_loop(const PacingSpec& p, std::int64_t h_ns, std::int64_t steps,
                             const RealTimeHooks& hooks, std::int64_t start_timeout_ns);

}  // namespace fjr
