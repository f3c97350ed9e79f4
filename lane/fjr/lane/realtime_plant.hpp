#pragma once
// The real-time side of the plant node: a thread that runs run_realtime_loop (pacing.hpp) for
// one episode. The node's command reader hands every accepted ControlCommand to on_command;
// the thread waits for the one it needs until its deadline, integrates the step with the
// command the loop chose (CommandHold) and reports the statistics when the episode ends.
// The thread never takes the node's lock: it publishes through the callbacks in Io, which
// must be safe to call from it (DDS writers are).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "fjr/core/command_hold.hpp"
#include "fjr/core/pacing.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

class RealTimePlant {
 public:
  struct Io {
    std::function<void(std::int64_t k)> send_state;           // PlantState(k) out
    std::function<void(const CommandData& applied)> advance;  // integrate [t_k, t_k+1]
    std::function<void(const LoopResult& r)> finished;        // on the thread, at the end
  };
  RealTimePlant() = default;
  ~RealTimePlant() { stop(); }
  RealTimePlant(const RealTimePlant&) = delete;
  RealTimePlant& operator=(const RealTimePlant&) = delete;

  // start_timeout_ns: how long step 0 may wait for ControlCommand(0) (RealTimeHooks).
  void start(const EpisodeSpec& spec, Io io, std::int64_t start_timeout_ns);
  // ControlCommand(k) received at `arrival_ns` (CLOCK_MONOTONIC), already checked.
  void on_command(std::int64_t k, const CommandData& c, std::int64_t arrival_ns);
  void stop();  // ends the loop (abort) and joins the thread
  bool running() const { return th_.joinable() && !done_; }
  bool done() const { return done_; }

 private:
  std::int64_t wait_command(std::int64_t k, std::int64_t until_ns,
                            const std::function<void(std::int64_t, std::int64_t)>& late);

  std::thread th_;
  std::mutex m_;
  std::condition_variable cv_;
  std::int64_t awaiting_ = -1;
  std::optional<CommandData> slot_;
  std::int64_t slot_arrival_ = -1;
  bool consumed_ = false;  // the loop took slot_ (else it came after its deadline)
  std::vector<std::pair<std::int64_t, std::int64_t>> late_;  // (step, arrival), bounded
  std::atomic<bool> stop_{false}, done_{false};
  CommandData fresh_;  // the thread's copy of ControlCommand(k)
  CommandHold hold_;
};

}  // namespace fjr
