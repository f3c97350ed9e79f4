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

#include "fjr/lane/claim_machine.hpp"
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

// The index of a node role in kRoles (names::kLaneRoles' order, as ClaimMachine counts roles).
std::size_t role_index(std::uint8_t role) {
  return static_cast<std::size_t>(std::find(kRoles.begin(), kRoles.end(), role) - kRoles.begin());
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
  ClaimMachine* claiming = nullptr;             // the claim under way (claim()), fed by on_ack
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
      if (claiming) {
        ClaimNode n;
        n.busy = a.kind() == wire::ACK_BUSY;
        n.host = host;
        n.pid = pid;
        n.detail = kv.count("owner") ? kv["owner"] : detail;
        claiming->answer(role_index(role), writer_prefix(info), n);
      }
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

  // Under mu. The claim (ClaimMachine): Control(claim) until every role answered and the
  // settle window ended; a refusal or a timeout releases whatever answered.
  ClaimResult claim(std::unique_lock<std::mutex>& lk, const Timeouts& t,
                    const std::function<std::string(Status&)>& check) {
    ClaimResult out;
    if (claimed) {
      for (auto r : kRoles) out.peers.push_back(peers[r]);
      return out;
    }
    const std::string me = format_kv({{"host", host_name()}, {"pid", std::to_string(getpid())}});
    ClaimMachine m(lane, ClaimTimes{t.claim_settle_s, t.ready_s, t.spec_resend_s}, monotonic_ns());
    claiming = &m;
    struct Unset {  // on every way out, exceptions included
      ClaimMachine*& p;
      ~Unset() { p = nullptr; }
    } unset{claiming};
    auto fail = [&](Status st, const std::string& why) {
      send_claim_control(wire::CONTROL_RELEASE, "refused");
      out.status = st;
      out.error = why;
      return out;
    };
    for (;;) {
      const std::int64_t now = monotonic_ns();
      const ClaimMachine::Action a = m.step(now);
      if (a.what == ClaimMachine::Do::refuse) return fail(Status::rejected, a.text);
      if (a.what == ClaimMachine::Do::claimed) break;
      if (check) {
        Status st = Status::peer_lost;
        lk.unlock();
        std::string r = check(st);
        lk.lock();
        if (!r.empty()) return fail(st, r);
      }
      if (a.what == ClaimMachine::Do::timeout) return fail(Status::timeout, a.text);
      if (a.what == ClaimMachine::Do::send_claim) {
        send_claim_control(wire::CONTROL_CLAIM, me);
        ++sent.claims;
      }
      cv.wait_for(lk, std::chrono::nanoseconds(a.wake_ns - now));
    }
    peers.clear();
    for (std::size_t i = 0; i < kRoles.size(); ++i) {
      LanePeer& p = peers[kRoles[i]];
      p.role = kRoles[i];
      p.role_name = role_name(kRoles[i]);
      p.guid_prefix = m.prefix(i);
      p.host = m.node(i).host;
      p.pid = m.node(i).pid;
      out.peers.push_back(p);
    }
    seen.clear();
    claimed = true;
    if (claimed_cb) claimed_cb(out.peers);
    return out;
  }

  // One episode's run (run()): what its phases share.
  struct Episode {
    const EpisodeSpec& spec;
    const ClientRunOptions& o;
    std::size_t B;
    std::string lane_s;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    Status abort_status = Status::peer_lost;
    double elapsed() const {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };

  EpisodeOutcome run(const EpisodeSpec& spec, const TraceSink& sink, const ClientRunOptions& o,
                     ClientRunStats* stats) {
    Episode e{spec, o, spec.members.size(), "lane " + std::to_string(lane)};
    wire::EpisodeSpec w;
    try {
      to_wire(spec, w);
    } catch (const WireError& err) {
      return failed_outcome(e.B, Status::invalid_input, std::string("episode spec: ") + err.what());
    }
    std::unique_lock<std::mutex> lk(mu);
    const auto before_start = [stats](EpisodeOutcome out) {
      if (stats && !out.members.empty() && out.members[0].status == Status::timeout)
        stats->timed_out_before_start = true;
      return out;
    };
    if (!claimed) {
      ClaimResult c = claim(lk, o.timeouts, o.check);
      if (!c.ok()) return before_start(failed_outcome(e.B, c.status, c.error));
    }
    begin_episode(e, sink, w);
    if (auto failed = ready_barrier(lk, e, w)) return before_start(*failed);
    const double ready_s = e.elapsed();
    if (o.progress) *o.progress << "fjr: " << e.lane_s << " ready in " << secs(ready_s) << " s\n";
    if (auto failed = step_until_result(lk, e)) return *failed;
    if (plant_failed()) return plant_failure(lk, e);
    return collect(lk, e, sink, stats, ready_s);
  }

  // A real-time plant that failed (deadline missed, watchdog) ends the episode itself.
  bool plant_failed() const { return plant_result && plant_result->status() != wire::STATUS_OK; }

  // Under mu: the episode's key and a clean slate, and its spec on the wire.
  void begin_episode(const Episode& e, const TraceSink& sink, wire::EpisodeSpec& w) {
    const ClientRunOptions& o = e.o;
    const Timeouts& t = o.timeouts;
    const std::size_t B = e.B;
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
  }

  // Under mu: the nodes' rejection or stopping, then the caller's check (lk released meanwhile);
  // the reason, and e.abort_status, or "".
  std::string episode_check(std::unique_lock<std::mutex>& lk, Episode& e) {
    if (!rejected.empty()) {
      e.abort_status = Status::rejected;
      return rejected;
    }
    if (!stopping.empty()) {
      e.abort_status = Status::peer_lost;
      return stopping;
    }
    if (!e.o.check) return "";
    lk.unlock();
    std::string r = e.o.check(e.abort_status);
    lk.lock();
    return r;
  }
  EpisodeOutcome abort_with(const Episode& e, Status st, const std::string& reason) {
    send_control(wire::CONTROL_ABORT, reason);
    return failed_outcome(e.B, st, reason);
  }

  // Under mu: the ready barrier. A failed outcome, or nothing when every node is ready.
  std::optional<EpisodeOutcome> ready_barrier(std::unique_lock<std::mutex>& lk, Episode& e,
                                              wire::EpisodeSpec& w) {
    const ClientRunOptions& o = e.o;
    const Timeouts& t = o.timeouts;
    const std::size_t B = e.B;
    const std::string& lane_s = e.lane_s;
    auto elapsed = [&e] { return e.elapsed(); };
    // The ready barrier: the spec at once, then again every spec_resend_s (100 ms) until all
    // three nodes are ready; the acks that wake the wait do not make it go out sooner.
    const std::size_t observers = static_cast<std::size_t>(std::max(0, o.observers));
    ResendPacer pacer(to_ns(t.spec_resend_s));
    while (observers_ready.size() < observers ||
           !std::all_of(kRoles.begin(), kRoles.end(), [&](auto r) { return ready.count(r); })) {
      if (!refused.empty())
        return failed_outcome(B, Status::invalid_input, "lane refused the episode: " + refused);
      if (std::string r = episode_check(lk, e); !r.empty()) return abort_with(e, e.abort_status, r);
      if (elapsed() > t.ready_s) {
        std::string missing;
        for (auto r : kRoles)
          if (!ready.count(r)) missing += std::string(missing.empty() ? "" : ", ") + role_name(r);
        if (observers_ready.size() < observers)
          missing += std::string(missing.empty() ? "" : ", ") +
                     std::to_string(observers - observers_ready.size()) + " of " +
                     std::to_string(observers) + " observers (dds.observers)";
        return abort_with(e, Status::timeout,
                          "no Ack(ready) from the " + missing + " of " + lane_s + " within " +
                              secs(t.ready_s) + " s");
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
    return std::nullopt;
  }

  // Under mu: START, then the steps until the result (or a real-time plant's failure). A failed
  // outcome, or nothing.
  std::optional<EpisodeOutcome> step_until_result(std::unique_lock<std::mutex>& lk, Episode& e) {
    const EpisodeSpec& spec = e.spec;
    const ClientRunOptions& o = e.o;
    const Timeouts& t = o.timeouts;
    const std::string& lane_s = e.lane_s;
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
    auto resends_now = [&] {
      std::uint64_t n = 0;
      for (const auto& [role, sn] : seen) n += sn.counters.resends();
      return n;
    };
    std::uint64_t resends_reported = resends_now();
    while ((!result && !plant_failed()) || !rejected.empty()) {
      if (std::string r = episode_check(lk, e); !r.empty()) return abort_with(e, e.abort_status, r);
      cv.wait_for(lk, std::chrono::milliseconds(10));
      if ((result || plant_failed()) && rejected.empty()) break;
      if (std::string r = episode_check(lk, e); !r.empty()) return abort_with(e, e.abort_status, r);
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
          return abort_with(e, Status::peer_lost,
                            std::string(role_name(r)) + " of " + lane_s + " (" +
                                peer_text(peers[r]) + ") lost: no lane status for " +
                                secs(t.status_loss_s) + " s");
        }
      }
      if (static_cast<double>(now - last_change_ns) * 1e-9 > t.client_step_s()) {
        // The nodes end the episode themselves after dds.step_timeout without progress; the
        // client waits client_step_margin_s longer for their report before it gives up.
        return abort_with(e, Status::timeout,
                          "no progress on " + lane_s + " for " + secs(t.client_step_s()) +
                              " s: dds.step_timeout = " + secs(t.step_s) +
                              " s, and no node reported it within " + secs(t.client_step_margin_s) +
                              " s more (last step " + std::to_string(last_step_seen) + ")");
      }
    }
    return std::nullopt;
  }

  // Under mu: a real-time plant's failure ends the episode (STOP to the others).
  EpisodeOutcome plant_failure(std::unique_lock<std::mutex>& lk, const Episode& e) {
    const wire::EpisodeResult pr = *plant_result;
    send_control(wire::CONTROL_STOP, wire_text(pr.reason()));
    lk.unlock();
    EpisodeOutcome out = failed_outcome(e.B, status_from_wire(pr.status()), wire_text(pr.reason()));
    out.timing = from_wire(pr.timing());
    out.wall_s = e.elapsed();
    return out;
  }

  // Under mu: the trace chunks, the members' results and the episode's numbers.
  EpisodeOutcome collect(std::unique_lock<std::mutex>& lk, Episode& e, const TraceSink& sink,
                         ClientRunStats* stats, double ready_s) {
    const Timeouts& t = e.o.timeouts;
    const std::string& lane_s = e.lane_s;
    const bool realtime = e.spec.pacing.mode == PacingMode::realtime;
    // The trace chunks of the episode (reliable; they may arrive just after the result).
    const std::uint32_t want = result->trace_chunks();
    const auto tdead = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(t.trace_wait_s));
    while ((chunks.size() < want || (realtime && !plant_result)) && rejected.empty() &&
           std::chrono::steady_clock::now() < tdead)
      cv.wait_for(lk, std::chrono::milliseconds(10));
    if (!rejected.empty()) return abort_with(e, Status::rejected, rejected);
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
    out.wall_s = e.elapsed();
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
