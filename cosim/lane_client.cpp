// The client side of one lane (lane_client.hpp).
#include "fjr/cosim/lane_client.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>

#include "fjr/cosim/node.hpp"
#include "fjr/cosim/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

struct LaneClient::Impl {
  Impl(Participant& p, std::uint32_t l)
      : lane(l),
        part(lane_partition(l)),
        spec_w(p, topics::spec, part, TopicClass::control),
        ctl_w(p, topics::control, part, TopicClass::control),
        ack_r(p, topics::ack, part, TopicClass::control,
              [this](const wire::Ack& a, const dds::SampleInfo&) { on_ack(a); }),
        result_r(p, topics::result, part, TopicClass::control,
                 [this](const wire::EpisodeResult& r, const dds::SampleInfo&) { on_result(r); }),
        trace_r(p, topics::trace, part, TopicClass::stream,
                [this](const wire::TraceChunk& c, const dds::SampleInfo&) { on_trace(c); }),
        status_r(p, topics::status, kStatusPartition, TopicClass::status,
                 [this](const wire::LaneStatus& s, const dds::SampleInfo&) { on_status(s); }) {
    std::random_device rd;
    nonce = (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
            static_cast<std::uint64_t>(monotonic_ns()) ^
            (static_cast<std::uint64_t>(getpid()) << 20);
    if (nonce == 0) nonce = 1;
  }

  std::uint32_t lane;
  std::string part;
  std::uint64_t nonce = 0;
  std::uint64_t episode = 0;
  Writer<wire::EpisodeSpecPubSubType> spec_w;
  Writer<wire::ControlPubSubType> ctl_w;

  std::mutex mu;
  std::condition_variable cv;
  EpisodeKey key{};
  std::set<std::uint8_t> ready;
  std::string refused;
  std::int64_t progress_step = -1, progress_ns = 0;
  std::optional<wire::EpisodeResult> result;
  std::optional<wire::EpisodeResult> plant_result;  // real time: the plant's timing or failure
  std::map<std::uint32_t, std::pair<std::uint32_t, std::vector<TraceRow>>> chunks;
  std::map<std::uint8_t, std::pair<std::int64_t, std::int32_t>> seen;  // role -> (time, pid)

  Reader<wire::AckPubSubType> ack_r;
  Reader<wire::EpisodeResultPubSubType> result_r;
  Reader<wire::TraceChunkPubSubType> trace_r;
  Reader<wire::LaneStatusPubSubType> status_r;

  void on_ack(const wire::Ack& a) {
    std::lock_guard<std::mutex> g(mu);
    if (!same_episode(a.header(), key)) return;
    switch (a.kind()) {
      case wire::ACK_READY:
        ready.insert(a.header().source_role());
        break;
      case wire::ACK_REFUSED:
        refused = a.detail().to_string();
        break;
      case wire::ACK_PROGRESS:
        if (a.code() == 0 && a.header().step() > progress_step) {
          progress_step = a.header().step();
          progress_ns = monotonic_ns();
        }
        break;
      default:
        break;
    }
    cv.notify_all();
  }
  void on_result(const wire::EpisodeResult& r) {
    std::lock_guard<std::mutex> g(mu);
    if (!same_episode(r.header(), key)) return;
    if (r.header().source_role() == wire::ROLE_PLANT) {
      plant_result = r;
    } else {
      result = r;
    }
    cv.notify_all();
  }
  void on_trace(const wire::TraceChunk& c) {
    std::lock_guard<std::mutex> g(mu);
    if (!same_episode(c.header(), key)) return;
    auto& e = chunks[c.chunk_index()];
    e.first = c.member();
    e.second.clear();
    for (const auto& r : c.rows()) e.second.push_back(from_wire(r));
    cv.notify_all();
  }
  void on_status(const wire::LaneStatus& s) {
    if (s.header().lane() != lane) return;
    std::lock_guard<std::mutex> g(mu);
    if (s.state() == wire::LANE_STOPPING) {
      seen.erase(s.header().source_role());
    } else {
      seen[s.header().source_role()] = {monotonic_ns(), s.pid()};
    }
  }

  void send_control(std::uint8_t kind, const std::string& reason) {
    wire::Control c;
    c.header(make_header(wire::ROLE_CLIENT, key, -1));
    c.kind(kind);
    c.reason(reason.substr(0, 255));
    ctl_w.write(c);
  }

  EpisodeOutcome run(const EpisodeSpec& spec, const TraceSink& sink, const ClientRunOptions& o,
                     ClientRunStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t B = spec.members.size();
    const std::string lane_s = "lane " + std::to_string(lane);
    const Timeouts& t = o.timeouts;
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    wire::EpisodeSpec w;
    try {
      to_wire(spec, w);
    } catch (const WireError& e) {
      return failed_outcome(B, Status::invalid_input, std::string("episode spec: ") + e.what());
    }
    std::unique_lock<std::mutex> lk(mu);
    key = EpisodeKey{lane, nonce, ++episode};
    ready.clear();
    refused.clear();
    progress_step = -1;
    progress_ns = 0;
    result.reset();
    plant_result.reset();
    chunks.clear();
    w.header(make_header(wire::ROLE_CLIENT, key, -1));
    w.trace().members().clear();
    if (sink && o.trace_every > 0)
      for (auto m : o.trace_members)
        if (m < B && w.trace().members().size() < wire::MAX_MEMBERS)
          w.trace().members().push_back(m);
    w.trace().every(w.trace().members().empty() ? 0u : static_cast<std::uint32_t>(o.trace_every));
    w.step_timeout_s(t.step_s);
    w.reserved(0);

    Status abort_status = Status::peer_lost;
    auto check = [&]() -> std::string {
      if (!o.check) return "";
      lk.unlock();
      std::string r = o.check(abort_status);
      lk.lock();
      return r;
    };
    auto abort_with = [&](Status st, const std::string& reason) {
      send_control(wire::CONTROL_ABORT, reason);
      return failed_outcome(B, st, reason);
    };

    // The ready barrier: the spec again every 100 ms until all three nodes are ready.
    const std::array<std::uint8_t, 3> roles = {wire::ROLE_PLANT, wire::ROLE_REFERENCE,
                                               wire::ROLE_CONTROLLER};
    while (ready.size() < 3 ||
           !std::all_of(roles.begin(), roles.end(), [&](auto r) { return ready.count(r); })) {
      if (!refused.empty())
        return failed_outcome(B, Status::invalid_input, "lane refused the episode: " + refused);
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      if (elapsed() > t.ready_s) {
        std::string missing;
        for (auto r : roles)
          if (!ready.count(r)) missing += std::string(missing.empty() ? "" : ", ") + role_name(r);
        return abort_with(Status::timeout, "no Ack(ready) from the " + missing + " of " + lane_s +
                                               " within " + secs(t.ready_s) + " s");
      }
      spec_w.write(w);
      cv.wait_for(lk, std::chrono::duration<double>(t.spec_resend_s));
    }
    const double ready_s = elapsed();
    if (o.progress) *o.progress << "fjr: " << lane_s << " ready in " << secs(ready_s) << " s\n";

    send_control(wire::CONTROL_START, "");
    auto last_start = std::chrono::steady_clock::now();
    std::int64_t last_step_seen = -1;
    std::int64_t last_change_ns = monotonic_ns();
    std::int64_t next_report = std::max<std::int64_t>(1, spec.steps / 10);
    const bool realtime = spec.pacing.mode == PacingMode::realtime;
    // A real-time plant that failed (deadline missed, watchdog) ends the episode itself.
    auto plant_failed = [&] { return plant_result && plant_result->status() != wire::STATUS_OK; };
    while (!result && !plant_failed()) {
      cv.wait_for(lk, std::chrono::milliseconds(10));
      if (result || plant_failed()) break;
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      const std::int64_t now = monotonic_ns();
      if (progress_step < 0 && std::chrono::steady_clock::now() - last_start >
                                   std::chrono::duration<double>(t.start_resend_s)) {
        send_control(wire::CONTROL_START, "");  // idempotent
        last_start = std::chrono::steady_clock::now();
      }
      if (progress_step != last_step_seen) {
        last_step_seen = progress_step;
        last_change_ns = now;
        if (o.progress && progress_step >= next_report) {
          *o.progress << "fjr: " << lane_s << " step " << progress_step << "/" << spec.steps
                      << "\n";
          while (next_report <= progress_step)
            next_report += std::max<std::int64_t>(1, spec.steps / 10);
        }
      }
      for (auto r : roles) {
        auto it = seen.find(r);
        if (it != seen.end() &&
            static_cast<double>(now - it->second.first) * 1e-9 > t.status_loss_s) {
          return abort_with(Status::peer_lost, std::string(role_name(r)) + " of " + lane_s +
                                                   " (pid " + std::to_string(it->second.second) +
                                                   ") lost: no lane status for " +
                                                   secs(t.status_loss_s) + " s");
        }
      }
      if (static_cast<double>(now - last_change_ns) * 1e-9 > t.client_step_s()) {
        return abort_with(Status::timeout, "no progress on " + lane_s + " for " +
                                               secs(t.client_step_s()) + " s (last step " +
                                               std::to_string(last_step_seen) + ")");
      }
    }
    if (plant_failed()) {
      const wire::EpisodeResult pr = *plant_result;
      send_control(wire::CONTROL_STOP, pr.reason().to_string());
      lk.unlock();
      EpisodeOutcome out =
          failed_outcome(B, status_from_wire(pr.status()), pr.reason().to_string());
      out.timing = from_wire(pr.timing());
      out.wall_s = elapsed();
      return out;
    }
    // The trace chunks of the episode (reliable; they may arrive just after the result).
    const std::uint32_t want = result->trace_chunks();
    const auto tdead = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(t.trace_wait_s));
    while ((chunks.size() < want || (realtime && !plant_result)) &&
           std::chrono::steady_clock::now() < tdead)
      cv.wait_for(lk, std::chrono::milliseconds(10));
    std::optional<TimingSummary> timing;
    if (plant_result) timing = from_wire(plant_result->timing());
    EpisodeOutcome out;
    const wire::EpisodeResult r = *result;
    auto got = std::move(chunks);
    chunks.clear();
    lk.unlock();
    for (const auto& m : r.members()) out.members.push_back(from_wire(m));
    out.timing = timing;
    if (realtime && !timing)
      for (auto& m : out.members)
        if (m.status == Status::ok) {
          m.status = Status::timeout;
          m.reason = "no timing report from the real-time plant of " + lane_s;
        }
    if (got.size() < want) {
      for (auto& m : out.members)
        if (m.status == Status::ok) {
          m.status = Status::timeout;
          m.reason = "trace incomplete: " + std::to_string(got.size()) + " of " +
                     std::to_string(want) + " chunks arrived";
        }
    }
    std::uint64_t rows = 0;
    if (sink)
      for (const auto& [idx, c] : got)
        for (const auto& row : c.second) {
          sink(c.first, row);
          ++rows;
        }
    out.wall_s = elapsed();
    if (stats) {
      stats->ready_s = ready_s;
      stats->loop_wall_s = static_cast<double>(r.wall_ns()) * 1e-9;
      stats->steps_done = r.steps_done();
      stats->trace_rows = rows;
      stats->controller_counters = r.counters();
    }
    return out;
  }
};

LaneClient::LaneClient(Participant& p, std::uint32_t lane)
    : impl_(std::make_unique<Impl>(p, lane)) {}
LaneClient::~LaneClient() = default;
EpisodeOutcome LaneClient::run(const EpisodeSpec& spec, const TraceSink& sink,
                               const ClientRunOptions& o, ClientRunStats* stats) {
  return impl_->run(spec, sink, o, stats);
}
void LaneClient::shutdown_lane() {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->send_control(wire::CONTROL_SHUTDOWN, "shutdown");
}
std::uint64_t LaneClient::nonce() const {
  return impl_->nonce;
}

}  // namespace fjr
