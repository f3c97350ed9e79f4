#include "pingpong.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <numeric>
#include <thread>

#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr::bench {

namespace {
constexpr const char* kPartition = "fjr.bench";
}

LatencyStats stats_of(std::vector<double> us) {
  LatencyStats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.median_us = us[us.size() / 2];
  s.p99_us =
      us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(us.size())))];
  s.mean_us = std::accumulate(us.begin(), us.end(), 0.0) / static_cast<double>(us.size());
  return s;
}

int run_pong(const DdsOptions& dds, double max_seconds) {
  Participant p(dds, "fjr-bench-pong");
  Writer<wire::PlantStatePubSubType> w(p, topics::state, kPartition, TopicClass::step);
  std::mutex mu;
  wire::PlantState reply;
  Reader<wire::ControlCommandPubSubType> r(
      p, topics::command, kPartition, TopicClass::step,
      [&](const wire::ControlCommand& c, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> g(mu);
        const std::size_t B = c.members().size();
        const std::size_t nodes = c.header().flags();
        if (reply.members().size() != B || (B && reply.members()[0].nodes().size() != 4 * nodes)) {
          reply.members().assign(B, wire::MemberState{});
          for (auto& m : reply.members()) m.nodes().assign(4 * nodes, 0.25);
        }
        reply.header(c.header());
        reply.header().source_role(wire::ROLE_PLANT);
        for (std::size_t m = 0; m < B; ++m) reply.members()[m].x()[0] = c.members()[m].u();
        w.write(reply);
      });
  const auto t0 = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > max_seconds)
      break;
  }
  return 0;
}

LatencyStats run_ping(const PingPongConfig& cfg) {
  Participant p(cfg.dds, "fjr-bench-ping");
  Writer<wire::ControlCommandPubSubType> w(p, topics::command, kPartition, TopicClass::step);
  std::mutex mu;
  std::condition_variable cv;
  wire::ControlCommand cmd;
  cmd.members().assign(static_cast<std::size_t>(cfg.members), wire::MemberCommand{});
  const EpisodeKey key{0, 0x5eed, 1};
  std::int64_t current = -1;  // step in flight
  std::int64_t sent_ns = 0;
  std::vector<double> rtts;
  rtts.reserve(static_cast<std::size_t>(cfg.round_trips));
  const std::int64_t total = cfg.warmup + cfg.round_trips;
  bool finished = false;

  auto send = [&](std::int64_t k) {  // caller holds mu
    cmd.header(make_header(wire::ROLE_CONTROLLER, key, k));
    cmd.header().flags(static_cast<std::uint32_t>(cfg.nodes));
    for (auto& m : cmd.members()) m.u(static_cast<double>(k));
    current = k;
    sent_ns = monotonic_ns();
    w.write(cmd);
  };

  Reader<wire::PlantStatePubSubType> r(
      p, topics::state, kPartition, TopicClass::step,
      [&](const wire::PlantState& s, const dds::SampleInfo&) {
        std::lock_guard<std::mutex> g(mu);
        if (!same_episode(s.header(), key) || s.header().step() != current || finished) return;
        const std::int64_t now = monotonic_ns();
        if (current >= cfg.warmup) rtts.push_back(static_cast<double>(now - sent_ns) * 1e-3);
        if (current + 1 < total) {
          send(current + 1);
        } else {
          finished = true;
          cv.notify_all();
        }
      });

  // Wait for the match, then start; resend step 0 until the first answer (best effort).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while ((w.matched() < 1 || r.matched() < 1) && std::chrono::steady_clock::now() < deadline &&
         !stop_requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (w.matched() < 1 || r.matched() < 1) throw DdsError("ping: the pong did not match in 15 s");
  std::unique_lock<std::mutex> lk(mu);
  send(0);
  std::int64_t last_seen = 0;
  auto last_progress = std::chrono::steady_clock::now();
  while (!finished && !stop_requested()) {
    cv.wait_for(lk, std::chrono::milliseconds(50));
    if (finished) break;
    const auto now = std::chrono::steady_clock::now();
    if (current != last_seen) {
      last_seen = current;
      last_progress = now;
    } else {
      if (now - last_progress > std::chrono::seconds(10))
        throw DdsError("ping: no answer for 10 s");
      send(current);  // lost (best effort): send the same step again
    }
  }
  lk.unlock();
  return stats_of(rtts);
}

}  // namespace fjr::bench
