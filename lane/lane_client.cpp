// The client side of one lane (lane_client.hpp).
#include "fjr/lane/lane_client.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "fjr/lane/node.hpp"
#include "fjr/lane/resend_pacer.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

namespace {
constexpr std::array<std::uint8_t, 3> kRoles = {wire::ROLE_PLANT, wire::ROLE_REFERENCE,
                                                wire::ROLE_CONTROLLER};

std::string peer_text(const LanePeer& p) {
  return "host " + p.host + ", pid " + std::to_string(p.pid) + ", GUID prefix " + p.guid_prefix;
}

// A pid as a claim answer or a status gives it (decimal, > 0); 0 otherwise.
std::int32_t parse_pid(const std::string& t) {
  std::int32_t v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc() && end == t.data() + t.size() && v > 0 ? v : 0;
}

std::int64_t to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}
}  // namespace

struct LaneClient::Impl {
  Impl(Participant& p, std::uint32_t l, const std::string& s)
      : lane(l),
        scope(s),
        part(lane_partition(l, s)),
        self_prefix(p.prefix_hex()),
        spec_w(p, topics::spec, part, record_writer_qos(TopicClass::control, p.options())),
        ctl_w(p, topics::control, part, TopicClass::control) {
    // One reader per writer role of the shared topics (topics.hpp): the topic names the role.
    for (std::uint8_t role :
         {wire::ROLE_PLANT, wire::ROLE_REFERENCE, wire::ROLE_CONTROLLER, wire::ROLE_OBSERVER})
      ack_r.push_back(std::make_unique<Reader<wire::AckPubSubType>>(
          p, topics::ack_of(role), part, TopicClass::control,
          [this, role](const wire::Ack& a, const dds::SampleInfo& i) { on_ack(a, i, role); }));
    for (std::uint8_t role : {wire::ROLE_PLANT, wire::ROLE_CONTROLLER})
      result_r.push_back(std::make_unique<Reader<wire::EpisodeResultPubSubType>>(
          p, topics::result_of(role), part, TopicClass::control,
          [this, role](const wire::EpisodeResult& r, const dds::SampleInfo& i) {
            on_result(r, i, role);
          }));
    trace_r = std::make_unique<Reader<wire::TraceChunkPubSubType>>(
        p, topics::trace, part, TopicClass::stream,
        [this](const wire::TraceChunk& c, const dds::SampleInfo& i) { on_trace(c, i); });
    for (std::uint8_t role : kRoles)
      status_r.push_back(std::make_unique<Reader<wire::LaneStatusPubSubType>>(
          p, topics::status_of(role), status_partition(s), TopicClass::status,
          [this, role](const wire::LaneStatus& st, const dds::SampleInfo& i) {
            on_status(st, i, role);
          }));
    std::random_device rd;
    nonce = (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
            static_cast<std::uint64_t>(monotonic_ns()) ^
            (static_cast<std::uint64_t>(getpid()) << 20);
    if (nonce == 0) nonce = 1;
  }

  std::uint32_t lane;
  std::string scope, part, self_prefix;
  std::uint64_t nonce = 0;
  std::uint64_t episode = 0;
  Writer<wire::EpisodeSpecPubSubType> spec_w;
  Writer<wire::ControlPubSubType> ctl_w;

  std::mutex mu;
  std::condition_variable cv;
  EpisodeKey key{};
  // Ownership: the answers to our claim, per role and participant.
  struct Answer {
    std::uint8_t kind = 0;  // ACK_CLAIMED / ACK_BUSY
    LanePeer peer;
    std::string detail;
  };
  std::map<std::uint8_t, std::map<std::string, Answer>> answers;
  std::map<std::uint8_t, LaneNodeId> expected;  // expect(): the only process of a role
  std::function<void(const std::vector<LanePeer>&)> claimed_cb;
  bool claimed = false;
  std::map<std::uint8_t, LanePeer> peers;  // the claimed node of each role
  // The running episode.
  std::set<std::uint8_t> ready;
  std::map<std::uint8_t, double> ready_at_s;
  std::string refused, rejected, stopping;
  std::set<std::string> observers_ready;  // writer GUIDs of ROLE_OBSERVER acks (docs/wire.md)
  std::int64_t progress_step = -1, progress_ns = 0;
  std::optional<wire::EpisodeResult> result;
  std::optional<wire::EpisodeResult> plant_result;  // real time: the plant's timing or failure
  std::map<std::uint32_t, std::pair<std::uint32_t, std::vector<TraceRow>>> chunks;
  std::int64_t episode_t0_ns = 0;
  struct Seen {
    std::int64_t last_ns = 0;
    wire::CounterSet counters;
    std::uint64_t forged = 0;
  };
  std::map<std::uint8_t, Seen> seen;  // status of the claimed nodes
  ClientIgnored ignored;
  ClientSent sent;

  // Last: they go first (no callback reaches the members above once they are gone).
  std::vector<std::unique_ptr<Reader<wire::AckPubSubType>>> ack_r;
  std::vector<std::unique_ptr<Reader<wire::EpisodeResultPubSubType>>> result_r;
  std::unique_ptr<Reader<wire::TraceChunkPubSubType>> trace_r;
  std::vector<std::unique_ptr<Reader<wire::LaneStatusPubSubType>>> status_r;

  const std::string& pin(std::uint8_t role) {
    static const std::string none;
    auto it = peers.find(role);
    return it == peers.end() ? none : it->second.guid_prefix;
  }
  // A sample of this lane that is not the lane's (see ClientIgnored): counted, never applied,
  // and it does not wake the waits.
  void ignore(std::uint64_t& counter, const dds::SampleInfo& info) {
    ++counter;
    if (ignored.first_writer.empty()) ignored.first_writer = writer_guid_text(info);
  }

  void on_ack(const wire::Ack& a, const dds::SampleInfo& info, std::uint8_t topic_role) {
    std::lock_guard<std::mutex> g(mu);
    const auto& h = a.header();
    const std::uint8_t role = h.source_role();
    if (role != topic_role) {
      if (h.lane() == lane) ignore(ignored.wrong_role, info);
      return;
    }
    if (a.kind() == wire::ACK_CLAIMED || a.kind() == wire::ACK_BUSY) {
      if (h.lane() != lane || h.run_nonce() != nonce || !is_node_role(role)) return;
      const std::string detail = wire_text(a.detail());
      auto kv = parse_kv(detail);  // "host=H;pid=P" (ACK_BUSY: and ";owner=...")
      const std::string host = kv["host"];
      const std::int32_t pid = parse_pid(kv["pid"]);
      if (auto e = expected.find(role);
          e != expected.end() && (host != e->second.host || pid != e->second.pid)) {
        ignore(ignored.claim_answers, info);  // not the process we started
        return;
      }
      Answer& an = answers[role][writer_prefix(info)];
      an.kind = a.kind();
      an.detail = kv.count("owner") ? kv["owner"] : detail;
      an.peer.role = role;
      an.peer.role_name = role_name(role);
      an.peer.guid_prefix = writer_prefix(info);
      an.peer.host = host;
      an.peer.pid = pid;
      cv.notify_all();
      return;
    }
    if (!same_episode(h, key)) return;
    if (role == wire::ROLE_OBSERVER && a.kind() == wire::ACK_READY) {
      // A foreign recorder (dds.observers): counted once per writer, never pinned.
      std::ostringstream guid;
      guid << info.sample_identity.writer_guid();
      observers_ready.insert(guid.str());
      cv.notify_all();
      return;
    }
    if (!is_node_role(role)) return;
    if (!claimed || writer_prefix(info) != pin(role)) {
      ignore(ignored.acks, info);
      return;
    }
    switch (a.kind()) {
      case wire::ACK_READY:
        if (!ready.count(role))
          ready_at_s[role] = static_cast<double>(monotonic_ns() - episode_t0_ns) * 1e-9;
        ready.insert(role);
        break;
      case wire::ACK_REFUSED:
        refused = wire_text(a.detail());
        break;
      case wire::ACK_ABORTED:
        if (rejected.empty()) rejected = wire_text(a.detail());
        break;
      case wire::ACK_PROGRESS:
        if (a.code() == 0 && h.step() > progress_step) {
          progress_step = h.step();
          progress_ns = monotonic_ns();
        }
        break;
      default:
        break;
    }
    cv.notify_all();
  }
  void on_result(const wire::EpisodeResult& r, const dds::SampleInfo& info,
                 std::uint8_t topic_role) {
    std::lock_guard<std::mutex> g(mu);
    if (r.header().source_role() != topic_role) {
      if (r.header().lane() == lane) ignore(ignored.wrong_role, info);
      return;
    }
    if (!same_episode(r.header(), key)) return;
    const std::uint8_t from = topic_role;
    if (!claimed || writer_prefix(info) != pin(from)) {
      ignore(ignored.results, info);
      return;
    }
    if (from == wire::ROLE_PLANT) {
      plant_result = r;
    } else {
      result = r;
    }
    cv.notify_all();
  }
  void on_trace(const wire::TraceChunk& c, const dds::SampleInfo& info) {
    std::lock_guard<std::mutex> g(mu);
    if (!same_episode(c.header(), key)) return;
    if (!claimed || writer_prefix(info) != pin(wire::ROLE_CONTROLLER)) {
      ignore(ignored.trace, info);
      return;
    }
    auto& e = chunks[c.chunk_index()];
    e.first = c.member();
    e.second.clear();
    for (const auto& r : c.rows()) e.second.push_back(from_wire(r));
    cv.notify_all();
  }
  void on_status(const wire::LaneStatus& s, const dds::SampleInfo& info, std::uint8_t topic_role) {
    if (s.header().lane() != lane) return;
    std::lock_guard<std::mutex> g(mu);
    const std::uint8_t role = s.header().source_role();
    if (role != topic_role) {
      ignore(ignored.wrong_role, info);
      return;
    }
    if (!claimed) return;
    if (writer_prefix(info) != pin(role)) {  // only the claimed nodes count
      ignore(ignored.status, info);
      return;
    }
    if (s.state() == wire::LANE_STOPPING) {
      seen.erase(role);
      const LanePeer& p = peers[role];
      if (key.episode != 0 && !result && stopping.empty())
        stopping = std::string(role_name(role)) + " of lane " + std::to_string(lane) + " (" +
                   peer_text(p) + ") announced that it is stopping";
      cv.notify_all();
    } else {
      Seen& e = seen[role];
      e.last_ns = monotonic_ns();
      e.counters = s.counters();
      e.forged = s.header().flags();
    }
  }

  void send_control(std::uint8_t kind, const std::string& reason) {
    wire::Control c;
    c.header(make_header(wire::ROLE_CLIENT, key, -1));
    c.kind(kind);
    c.reason(safe_text(reason, 255));
    ctl_w.write(c);
  }
  void send_claim_control(std::uint8_t kind, const std::string& reason) {
    wire::Control c;
    c.header(make_header(wire::ROLE_CLIENT, EpisodeKey{lane, nonce, 0}, -1));
    c.kind(kind);
    c.reason(safe_text(reason, 255));
    ctl_w.write(c);
  }

  // Under mu. Sends CONTROL_CLAIM until every role answered, then a little longer so that a
  // second node of a role shows up; refuses busy nodes and two nodes of one role. The claim
  // goes out at once and then at most every spec_resend_s (ResendPacer), however often the
  // answers wake the wait.
  ClaimResult claim(std::unique_lock<std::mutex>& lk, const Timeouts& t,
                    const std::function<std::string(Status&)>& check) {
    ClaimResult out;
    if (claimed) {
      for (auto r : kRoles) out.peers.push_back(peers[r]);
      return out;
    }
    answers.clear();
    const std::string lane_s = "lane " + std::to_string(lane);
    const std::string me = format_kv({{"host", host_name()}, {"pid", std::to_string(getpid())}});
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    double all_at = -1;
    ResendPacer pacer(to_ns(t.spec_resend_s));
    auto fail = [&](Status st, const std::string& why) {
      send_claim_control(wire::CONTROL_RELEASE, "refused");
      answers.clear();
      out.status = st;
      out.error = why;
      return out;
    };
    for (;;) {
      // Two participants answering for one role: refused, both named.
      for (auto r : kRoles) {
        auto it = answers.find(r);
        if (it == answers.end() || it->second.size() < 2) continue;
        std::string who;
        for (const auto& [pre, an] : it->second)
          who += (who.empty() ? "" : "; ") + (an.kind == wire::ACK_CLAIMED
                                                  ? peer_text(an.peer)
                                                  : "GUID prefix " + pre + ", " + an.detail);
        return fail(Status::rejected, std::to_string(it->second.size()) + " " + role_name(r) +
                                          " nodes answer on " + lane_s + " (" + who +
                                          "): refused, stop all but one");
      }
      for (auto r : kRoles) {
        auto it = answers.find(r);
        if (it == answers.end()) continue;
        for (const auto& [pre, an] : it->second)
          if (an.kind == wire::ACK_BUSY)
            return fail(Status::rejected, lane_s + " is busy: its " + role_name(r) +
                                              " (GUID prefix " + pre + ") is " + an.detail);
      }
      const bool all =
          std::all_of(kRoles.begin(), kRoles.end(), [&](auto r) { return answers.count(r) != 0; });
      if (all && all_at < 0) all_at = elapsed();
      if (all && elapsed() - all_at >= t.claim_settle_s) break;
      if (check) {
        Status st = Status::peer_lost;
        lk.unlock();
        std::string r = check(st);
        lk.lock();
        if (!r.empty()) return fail(st, r);
      }
      if (elapsed() > t.ready_s) {
        std::string missing;
        for (auto r : kRoles)
          if (!answers.count(r)) missing += std::string(missing.empty() ? "" : ", ") + role_name(r);
        return fail(Status::timeout, "no answer to the claim from the " + missing + " of " +
                                         lane_s + " within " + secs(t.ready_s) + " s");
      }
      const std::int64_t now = monotonic_ns();
      if (pacer.due(now)) {
        send_claim_control(wire::CONTROL_CLAIM, me);
        pacer.sent(now);
        ++sent.claims;
      }
      // Until the next claim is due, the settle window ends or the timeout, unless an answer
      // comes first.
      double wake_s = static_cast<double>(pacer.next_ns(now) - now) * 1e-9;
      if (all_at >= 0) wake_s = std::min(wake_s, all_at + t.claim_settle_s - elapsed());
      wake_s = std::min(wake_s, t.ready_s - elapsed() + 1e-3);
      cv.wait_for(lk, std::chrono::duration<double>(std::max(wake_s, 1e-3)));
    }
    peers.clear();
    for (auto r : kRoles) {
      peers[r] = answers[r].begin()->second.peer;
      out.peers.push_back(peers[r]);
    }
    seen.clear();
    claimed = true;
    if (claimed_cb) claimed_cb(out.peers);
    return out;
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
    if (!claimed) {
      ClaimResult c = claim(lk, t, o.check);
      if (!c.ok()) return failed_outcome(B, c.status, c.error);
    }
    key = EpisodeKey{lane, nonce, ++episode};
    episode_t0_ns = monotonic_ns();
    ready.clear();
    ready_at_s.clear();
    observers_ready.clear();
    refused.clear();
    rejected.clear();
    stopping.clear();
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
    w.observers(static_cast<std::uint32_t>(std::max(0, o.observers)));

    Status abort_status = Status::peer_lost;
    auto check = [&]() -> std::string {
      if (!rejected.empty()) {
        abort_status = Status::rejected;
        return rejected;
      }
      if (!stopping.empty()) {
        abort_status = Status::peer_lost;
        return stopping;
      }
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

    // The ready barrier: the spec at once, then again every spec_resend_s (100 ms) until all
    // three nodes are ready; the acks that wake the wait do not make it go out sooner.
    const std::size_t observers = static_cast<std::size_t>(std::max(0, o.observers));
    ResendPacer pacer(to_ns(t.spec_resend_s));
    while (observers_ready.size() < observers ||
           !std::all_of(kRoles.begin(), kRoles.end(), [&](auto r) { return ready.count(r); })) {
      if (!refused.empty())
        return failed_outcome(B, Status::invalid_input, "lane refused the episode: " + refused);
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      if (elapsed() > t.ready_s) {
        std::string missing;
        for (auto r : kRoles)
          if (!ready.count(r)) missing += std::string(missing.empty() ? "" : ", ") + role_name(r);
        if (observers_ready.size() < observers)
          missing += std::string(missing.empty() ? "" : ", ") +
                     std::to_string(observers - observers_ready.size()) + " of " +
                     std::to_string(observers) + " observers (dds.observers)";
        return abort_with(Status::timeout, "no Ack(ready) from the " + missing + " of " + lane_s +
                                               " within " + secs(t.ready_s) + " s");
      }
      const std::int64_t now = monotonic_ns();
      if (pacer.due(now)) {
        spec_w.write(w);
        pacer.sent(now);
        ++sent.specs;
      }
      const double wake_s = std::min(static_cast<double>(pacer.next_ns(now) - now) * 1e-9,
                                     t.ready_s - elapsed() + 1e-3);
      cv.wait_for(lk, std::chrono::duration<double>(std::max(wake_s, 1e-3)));
    }
    const double ready_s = elapsed();
    if (o.progress) *o.progress << "fjr: " << lane_s << " ready in " << secs(ready_s) << " s\n";

    // START names the pinned peers: from now on each node takes per-step samples only from them.
    LanePins pins;
    pins.plant = pin(wire::ROLE_PLANT);
    pins.reference = pin(wire::ROLE_REFERENCE);
    pins.controller = pin(wire::ROLE_CONTROLLER);
    const std::string start_reason = format_pins(pins);
    send_control(wire::CONTROL_START, start_reason);
    auto last_start = std::chrono::steady_clock::now();
    std::int64_t last_step_seen = -1;
    std::int64_t last_change_ns = monotonic_ns();
    std::int64_t next_report = std::max<std::int64_t>(1, spec.steps / 10);
    const bool realtime = spec.pacing.mode == PacingMode::realtime;
    // A real-time plant that failed (deadline missed, watchdog) ends the episode itself.
    auto plant_failed = [&] { return plant_result && plant_result->status() != wire::STATUS_OK; };
    auto resends_now = [&] {
      std::uint64_t n = 0;
      for (const auto& [r, e] : seen) n += e.counters.resends();
      return n;
    };
    std::uint64_t resends_reported = resends_now();
    while ((!result && !plant_failed()) || !rejected.empty()) {
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      cv.wait_for(lk, std::chrono::milliseconds(10));
      if ((result || plant_failed()) && rejected.empty()) break;
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      const std::int64_t now = monotonic_ns();
      if (progress_step < 0 && std::chrono::steady_clock::now() - last_start >
                                   std::chrono::duration<double>(t.start_resend_s)) {
        send_control(wire::CONTROL_START, start_reason);  // idempotent
        last_start = std::chrono::steady_clock::now();
      }
      if (progress_step != last_step_seen) {
        last_step_seen = progress_step;
        last_change_ns = now;
        if (o.progress && progress_step >= next_report) {
          *o.progress << "fjr: " << lane_s << " step " << progress_step << "/" << spec.steps;
          const std::uint64_t resends = resends_now();
          if (resends > resends_reported + static_cast<std::uint64_t>(spec.steps / 100 + 10))
            *o.progress << " (warning: " << resends - resends_reported
                        << " resends since the last report: messages are being lost)";
          resends_reported = resends;
          *o.progress << "\n";
          while (next_report <= progress_step)
            next_report += std::max<std::int64_t>(1, spec.steps / 10);
        }
      }
      for (auto r : kRoles) {
        auto it = seen.find(r);
        if (it != seen.end() &&
            static_cast<double>(now - it->second.last_ns) * 1e-9 > t.status_loss_s) {
          return abort_with(Status::peer_lost, std::string(role_name(r)) + " of " + lane_s + " (" +
                                                   peer_text(peers[r]) +
                                                   ") lost: no lane status for " +
                                                   secs(t.status_loss_s) + " s");
        }
      }
      if (static_cast<double>(now - last_change_ns) * 1e-9 > t.client_step_s()) {
        // The nodes end the episode themselves after dds.step_timeout without progress; the
        // client waits client_step_margin_s longer for their report before it gives up.
        return abort_with(Status::timeout,
                          "no progress on " + lane_s + " for " + secs(t.client_step_s()) +
                              " s: dds.step_timeout = " + secs(t.step_s) +
                              " s, and no node reported it within " + secs(t.client_step_margin_s) +
                              " s more (last step " + std::to_string(last_step_seen) + ")");
      }
    }
    if (plant_failed()) {
      const wire::EpisodeResult pr = *plant_result;
      send_control(wire::CONTROL_STOP, wire_text(pr.reason()));
      lk.unlock();
      EpisodeOutcome out = failed_outcome(B, status_from_wire(pr.status()), wire_text(pr.reason()));
      out.timing = from_wire(pr.timing());
      out.wall_s = elapsed();
      return out;
    }
    // The trace chunks of the episode (reliable; they may arrive just after the result).
    const std::uint32_t want = result->trace_chunks();
    const auto tdead = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(t.trace_wait_s));
    while ((chunks.size() < want || (realtime && !plant_result)) && rejected.empty() &&
           std::chrono::steady_clock::now() < tdead)
      cv.wait_for(lk, std::chrono::milliseconds(10));
    if (!rejected.empty()) return abort_with(Status::rejected, rejected);
    std::optional<TimingSummary> timing;
    if (plant_result) timing = from_wire(plant_result->timing());
    EpisodeOutcome out;
    const wire::EpisodeResult r = *result;
    auto got = std::move(chunks);
    chunks.clear();
    NodeReports reports;
    for (auto role : kRoles) {
      NodeReport nr;
      nr.peer = peers[role];
      nr.ready_s = ready_at_s.count(role) ? ready_at_s[role] : -1;
      if (seen.count(role)) {
        nr.counters = seen[role].counters;
        nr.forged = seen[role].forged;
      }
      reports.nodes.push_back(nr);
    }
    reports.client_forged = ignored.acks + ignored.results + ignored.trace;
    lk.unlock();
    for (const auto& m : r.members()) out.members.push_back(from_wire(m));
    out.timing = timing;
    if (out.timing) {  // the controller's answering thread (its result's timing.scheduling)
      try {
        out.timing->controller_scheduling = scheduling_from_wire(r.timing());
      } catch (const WireError&) {
      }
    }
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
      stats->step_median_ns = r.step_median_ns();
      stats->step_p99_ns = r.step_p99_ns();
      stats->trace_rows = rows;
      stats->controller_counters = r.counters();
      stats->nodes = std::move(reports);
    }
    return out;
  }
};

LaneClient::LaneClient(Participant& p, std::uint32_t lane, const std::string& scope)
    : impl_(std::make_unique<Impl>(p, lane, scope)) {}
LaneClient::~LaneClient() {
  // A client that goes frees its nodes at once (else they wait until its participant's
  // liveliness lapses). Nothing here may throw.
  try {
    if (claimed()) release();
  } catch (...) {
  }
}
EpisodeOutcome LaneClient::run(const EpisodeSpec& spec, const TraceSink& sink,
                               const ClientRunOptions& o, ClientRunStats* stats) {
  return impl_->run(spec, sink, o, stats);
}
ClaimResult LaneClient::claim(const Timeouts& t, const std::function<std::string(Status&)>& check) {
  std::unique_lock<std::mutex> lk(impl_->mu);
  return impl_->claim(lk, t, check);
}
void LaneClient::release() {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->send_claim_control(wire::CONTROL_RELEASE, "release");
  impl_->claimed = false;
  impl_->peers.clear();
}
bool LaneClient::claimed() const {
  std::lock_guard<std::mutex> g(impl_->mu);
  return impl_->claimed;
}
std::vector<LanePeer> LaneClient::peers() const {
  std::lock_guard<std::mutex> g(impl_->mu);
  std::vector<LanePeer> v;
  for (const auto& [r, p] : impl_->peers) v.push_back(p);
  return v;
}
void LaneClient::shutdown_lane() {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->send_control(wire::CONTROL_SHUTDOWN, "shutdown");
}
std::uint64_t LaneClient::nonce() const {
  return impl_->nonce;
}
void LaneClient::expect(std::uint8_t role, const LaneNodeId& id) {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->expected[role] = id;
}
void LaneClient::on_claimed(std::function<void(const std::vector<LanePeer>&)> f) {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->claimed_cb = std::move(f);
}
ClientIgnored LaneClient::ignored() const {
  std::lock_guard<std::mutex> g(impl_->mu);
  return impl_->ignored;
}
ClientSent LaneClient::sent() const {
  std::lock_guard<std::mutex> g(impl_->mu);
  return impl_->sent;
}
const std::string& LaneClient::scope() const {
  return impl_->scope;
}

}  // namespace fjr
