#include "fjr/lane/realtime_plant.hpp"

#include <chrono>

#include "fjr/core/realtime_start.hpp"

namespace fjr {

namespace {
constexpr std::size_t kMaxLate = 4096;  // late commands kept between two steps
}

void RealTimePlant::start(const EpisodeSpec& spec, Io io, std::int64_t start_timeout_ns) {
  stop();
  stop_ = false;
  done_ = false;
  awaiting_ = -1;
  slot_.reset();
  consumed_ = false;
  late_.clear();
  hold_.reset();
  th_ = std::thread([this, spec, io = std::move(io), start_timeout_ns] {
    // Policy, priority, CPU and memory lock before the first step (scheduling.hpp).
    const SchedulingReport sched = apply_scheduling(spec.pacing.scheduling);
    RealTimeHooks h;
    h.send_state = [&](std::int64_t k) {
      {
        std::lock_guard<std::mutex> g(m_);
        // ControlCommand(k-1) that came after its deadline but before this step: only its
        // lateness counts
        if (slot_ && !consumed_ && late_.size() < kMaxLate)
          late_.emplace_back(awaiting_, slot_arrival_);
        awaiting_ = k;  // before the state leaves: the answer may come at once
        slot_.reset();
        consumed_ = false;
      }
      io.send_state(k);
    };
    h.wait_command = [&](std::int64_t k, std::int64_t until,
                         const std::function<void(std::int64_t, std::int64_t)>& late) {
      return wait_command(k, until, late);
    };
    h.apply = [&](std::int64_t, Applied a) {
      io.advance(hold_.choose(a, &fresh_, spec.members.size(), spec.pacing.safe_torque));
    };
    h.stopped = [&] { return stop_.load(); };
    LoopResult r = run_realtime_loop(spec.pacing, spec.h_ns, spec.steps, h, start_timeout_ns);
    r.timing.scheduling = sched;
    done_ = true;
    if (r.end != LoopEnd::stopped) io.finished(r);
  });
}

void RealTimePlant::on_command(std::int64_t k, const CommandData& c, std::int64_t arrival_ns) {
  std::lock_guard<std::mutex> g(m_);
  if (k == awaiting_) {
    if (slot_) return;  // a resend
    slot_ = c;
    slot_arrival_ = arrival_ns;
    cv_.notify_all();
  } else if (k < awaiting_ && late_.size() < kMaxLate) {
    late_.emplace_back(k, arrival_ns);  // too late for its step: only its lateness counts
  }
}

std::int64_t RealTimePlant::wait_command(
    std::int64_t k, std::int64_t until_ns,
    const std::function<void(std::int64_t, std::int64_t)>& late) {
  std::unique_lock<std::mutex> lk(m_);
  const std::chrono::steady_clock::time_point tp{std::chrono::nanoseconds(until_ns)};
  cv_.wait_until(lk, tp, [&] { return (slot_ && awaiting_ == k) || stop_.load(); });
  auto l = std::move(late_);
  late_.clear();
  std::int64_t arrival = -1;
  if (slot_ && awaiting_ == k) {
    fresh_ = *slot_;
    arrival = slot_arrival_;
    consumed_ = true;
  }
  lk.unlock();
  for (const auto& [j, t] : l) late(j, t);
  return arrival;
}

void RealTimePlant::stop() {
  stop_ = true;
  {
    std::lock_guard<std::mutex> g(m_);
    cv_.notify_all();
  }
  if (th_.joinable()) th_.join();
}

}  // namespace fjr
