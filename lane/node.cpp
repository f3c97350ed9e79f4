#include "fjr/lane/node.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <sstream>
#include <thread>

#include "fjr/config/scenario.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/version.hpp"
#include "fjr/dds/shm_cleanup.hpp"

namespace fjr {

const char* to_string(NodeRole r) {
  switch (r) {
    case NodeRole::plant:
      return names::kPlant.data();
    case NodeRole::reference:
      return names::kReference.data();
    case NodeRole::controller:
      return names::kController.data();
  }
  return "?";
}

std::uint8_t wire_role(NodeRole r) {
  switch (r) {
    case NodeRole::plant:
      return wire::ROLE_PLANT;
    case NodeRole::reference:
      return wire::ROLE_REFERENCE;
    case NodeRole::controller:
      return wire::ROLE_CONTROLLER;
  }
  return wire::ROLE_NONE;
}

const char* role_name(std::uint8_t r) {
  switch (r) {
    case wire::ROLE_PLANT:
      return names::kPlant.data();
    case wire::ROLE_REFERENCE:
      return names::kReference.data();
    case wire::ROLE_CONTROLLER:
      return names::kController.data();
    case wire::ROLE_CLIENT:
      return "client";
    case wire::ROLE_OBSERVER:
      return names::kObserver.data();
  }
  return "unknown role";
}

bool is_node_role(std::uint8_t r) {
  return r == wire::ROLE_PLANT || r == wire::ROLE_REFERENCE || r == wire::ROLE_CONTROLLER;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

namespace {
constexpr std::int64_t kStatusPeriodNs = 250'000'000;
constexpr int kTickMs = 5;
constexpr int kBusyTickMs = 1;  // while an episode runs: resends at millisecond resolution
}  // namespace

Node::Node(NodeRole role, const NodeOptions& opt)
    : opt_(opt),
      role_(role),
      wrole_(wire_role(role)),
      p_(opt.dds, std::string("fjr-") + to_string(role) + "-lane" + std::to_string(opt.lane), true),
      part_(lane_partition(opt.lane, opt.scope)),
      ack_w_(p_, topics::ack_of(wrole_), part_, TopicClass::control),
      status_w_(p_, topics::status_of(wrole_), status_partition(opt.scope),
                record_writer_qos(TopicClass::status, p_.options())) {
  if (!opt.owner.empty()) {
    owner_ = opt.owner;
    owner_fixed_ = true;
    owner_text_ = "the launcher with GUID prefix " + owner_;
  }
}

int Node::run() {
  // Entities that deliver episodes are created last, once the derived node is complete.
  spec_r_ = std::make_unique<Reader<wire::EpisodeSpecPubSubType>>(
      p_, topics::spec, part_, TopicClass::control,
      [this](const wire::EpisodeSpec& s, const dds::SampleInfo& i) { on_spec(s, i); });
  ctl_r_ = std::make_unique<Reader<wire::ControlPubSubType>>(
      p_, topics::control, part_, TopicClass::control,
      [this](const wire::Control& c, const dds::SampleInfo& i) { on_control(c, i); });
  ctl_r_->on_unmatched([this](const std::string& prefix) { on_owner_unmatched(prefix); });
  p_.enable();  // every endpoint exists: announce them all at once
  std::int64_t next_status = 0;
  bool busy = false;
  while (!stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(busy ? kBusyTickMs : kTickMs));
    const std::int64_t now = monotonic_ns();
    {
      std::lock_guard<std::mutex> g(mu_);
      if (shutdown_) break;
      try_ready();
      if (have_episode_ && started_ && !finished_) tick(now);
      busy = have_episode_ && started_ && !finished_;
      // Real time with a scheduling request: this thread (ticks, status, resends) writes
      // through the same DDS and shared-memory locks as the paced and receive threads; left
      // under SCHED_OTHER, a busy machine preempts it while it holds one of them and the paced
      // loop stalls for milliseconds (measured: watchdog firings; docs/realtime.md).
      if (busy && spec_.pacing.mode == PacingMode::realtime && opt_.scheduling.requested() &&
          !sched_paced_only()) {
        std::string w;
        if (apply_scheduling_once_per_thread(opt_.scheduling, &w) && !w.empty())
          log("scheduling of the node's main thread: " + w);
      }
      if (opt_.verbose && have_episode_ && !ready_sent_ && now - last_diag_ > 1'000'000'000) {
        log("waiting for matches: " + match_text());
        last_diag_ = now;
      }
    }
    if (now >= next_status) {
      publish_status(wire::LANE_IDLE);
      next_status = now + kStatusPeriodNs;
    }
  }
  {
    std::lock_guard<std::mutex> g(mu_);
    if (have_episode_ && started_ && !finished_) on_abort();  // e.g. a paced plant's thread
  }
  publish_status(wire::LANE_STOPPING);
  if (opt_.verbose) log("stopping");
  p_.close();  // deletes every entity before the members their listeners use
  // 0 only when the owner shut the node down; a stop signal gives 128 + the signal.
  return shutdown_ || stop_signal() == 0 ? 0 : stopped_exit_code(stop_signal());
}

void Node::log(const std::string& m) const {
  std::cerr << "fjr-" << to_string(role_) << "[lane " << opt_.lane << "]: " << m << "\n";
}

bool Node::accept_header(const wire::MsgHeader& h) {
  ++cnt_.received();
  if (h.version() != kWireProtocolVersion) {
    ++cnt_.bad_version();
    return false;
  }
  if (!have_episode_ || !same_episode(h, key_)) {
    ++cnt_.foreign();
    return false;
  }
  return true;
}

void Node::send_ack(std::uint8_t kind, const EpisodeKey& key, std::int64_t step, std::int64_t code,
                    const std::string& detail) {
  wire::Ack a;
  a.header(make_header(wrole_, key, step));
  a.kind(kind);
  a.code(code);
  a.detail(safe_text(detail, 255));
  a.counters(counters_now());
  ack_w_.write(a);
}

wire::CounterSet Node::counters_now() const {
  wire::CounterSet c = cnt_;
  c.malformed(c.malformed() + p_.malformed()->count());
  return c;
}

void Node::try_ready() {
  if (have_episode_ && !ready_sent_ && connected()) {
    send_ack(wire::ACK_READY, key_, -1, 0, "");
    ready_sent_ = true;
  }
}

void Node::on_spec(const wire::EpisodeSpec& w, const dds::SampleInfo& info) {
  std::lock_guard<std::mutex> g(mu_);
  ++cnt_.received();
  const auto& h = w.header();
  if (h.version() != kWireProtocolVersion) {
    ++cnt_.bad_version();
    return;
  }
  if (h.lane() != opt_.lane || owner_.empty() || writer_prefix(info) != owner_) {
    ++cnt_.foreign();  // another lane, or not the owner (a free node must be claimed first)
    return;
  }
  const EpisodeKey k = key_of(h);
  if (have_episode_ && k == key_) {  // the client sends the spec until everyone is ready
    ++cnt_.duplicate();
    if (ready_sent_) send_ack(wire::ACK_READY, key_, -1, 0, "");
    return;
  }
  EpisodeSpec s;
  try {
    s = from_wire(w);
    for (auto m : w.trace().members())
      if (m >= s.members.size())
        throw WireError("trace member " + std::to_string(m) + " out of range");
    // 0: the default; the plant turns it into int64 nanoseconds (dds.step_timeout's bound).
    if (!(w.step_timeout_s() >= 0 && w.step_timeout_s() <= kMaxWaitS))
      throw WireError("step_timeout_s out of range: " + std::to_string(w.step_timeout_s()));
  } catch (const std::exception& e) {
    ++cnt_.malformed();
    send_ack(wire::ACK_REFUSED, k, -1, 0, std::string(to_string(role_)) + ": " + e.what());
    return;
  }
  if (have_episode_ && started_ && !finished_) on_abort();
  key_ = k;
  spec_ = s;
  timeouts_.step_s = w.step_timeout_s() > 0 ? w.step_timeout_s() : Timeouts{}.step_s;
  trace_members_.assign(w.trace().members().begin(), w.trace().members().end());
  trace_every_ = static_cast<int>(w.trace().every());
  observers_ = static_cast<int>(
      std::min<std::uint32_t>(w.observers(), static_cast<std::uint32_t>(kMaxObservers)));
  have_episode_ = true;
  ready_sent_ = started_ = finished_ = false;
  pinned_ = false;
  forged_logged_ = false;
  unverified_.clear();
  try {
    on_new_episode(w);
  } catch (const std::exception& e) {
    have_episode_ = false;
    ++cnt_.malformed();
    send_ack(wire::ACK_REFUSED, k, -1, 0, std::string(to_string(role_)) + ": " + e.what());
    return;
  }
  ++cnt_.accepted();
  if (opt_.verbose) log("episode " + std::to_string(k.episode) + " accepted");
  try_ready();
}

void Node::on_control(const wire::Control& c, const dds::SampleInfo& info) {
  std::lock_guard<std::mutex> g(mu_);
  ++cnt_.received();
  const auto& h = c.header();
  if (h.version() != kWireProtocolVersion) {
    ++cnt_.bad_version();
    return;
  }
  if (h.lane() != opt_.lane) {
    ++cnt_.foreign();
    return;
  }
  if (c.kind() == wire::CONTROL_CLAIM) {
    on_claim(c, info);
    return;
  }
  if (owner_.empty() || writer_prefix(info) != owner_) {
    ++cnt_.foreign();  // only the owner's Control is obeyed, SHUTDOWN included
    if (opt_.verbose)
      log("ignored Control(" + std::to_string(c.kind()) + ") from " + writer_guid_text(info) +
          ", not the owner");
    return;
  }
  if (c.kind() == wire::CONTROL_SHUTDOWN) {
    shutdown_ = true;
    return;
  }
  if (c.kind() == wire::CONTROL_RELEASE) {
    if (have_episode_ && started_ && !finished_) on_abort();
    have_episode_ = false;
    if (!owner_fixed_) {
      if (opt_.verbose) log("released by " + owner_text_);
      owner_.clear();
      owner_text_.clear();
    }
    return;
  }
  if (!have_episode_ || !same_episode(h, key_)) {
    ++cnt_.foreign();
    return;
  }
  switch (c.kind()) {
    case wire::CONTROL_START:
      if (!ready_sent_) {
        ++cnt_.stale();  // the client sends start again
      } else if (started_) {
        ++cnt_.duplicate();
      } else if (auto pins = parse_pins(c.reason().to_string()); !pins) {
        ++cnt_.malformed();  // START names the pinned peers
      } else {
        started_ = true;
        pins_ = *pins;
        pinned_ = true;
        for (const auto& u : unverified_)
          if (u.prefix != pin_of(u.role)) {
            ++forged_;
            on_forged("forged " + u.what + " on " + lane_text() + " from writer " + u.guid +
                      " (the " + role_name(u.role) + " pinned at the ready barrier is " +
                      pin_of(u.role) + ")");
            return;
          }
        unverified_.clear();
        on_start(monotonic_ns());
      }
      break;
    case wire::CONTROL_STOP:
    case wire::CONTROL_ABORT:
      if (started_ && !finished_) on_abort();
      have_episode_ = false;
      break;
    default:
      ++cnt_.malformed();
  }
}

void Node::on_claim(const wire::Control& c, const dds::SampleInfo& info) {
  const std::string w = writer_prefix(info);
  const EpisodeKey k{opt_.lane, c.header().run_nonce(), 0};
  auto kv = parse_kv(wire_text(c.reason()));
  const std::string who = "client nonce " + std::to_string(c.header().run_nonce()) + " (host " +
                          kv["host"] + ", pid " + kv["pid"] + ", GUID prefix " + w + ")";
  if (owner_.empty()) {
    owner_ = w;
    owner_text_ = who;
    if (opt_.verbose) log("claimed by " + who);
  } else if (w != owner_) {
    ++cnt_.foreign();
    // Which node answers first (the client compares host and pid with the node it expects),
    // then whose it is; the owner's text has no ';' (it is built from parse_kv values).
    send_ack(wire::ACK_BUSY, k, -1, 0,
             "host=" + host_name() + ";pid=" + std::to_string(getpid()) + ";owner=owned by " +
                 owner_text_);
    return;
  } else if (!owner_fixed_) {
    owner_text_ = who;  // the owner's participant again (a new client on it)
  }
  send_ack(wire::ACK_CLAIMED, k, -1, 0,
           format_kv({{"host", host_name()}, {"pid", std::to_string(getpid())}}));
}

void Node::on_owner_unmatched(const std::string& prefix) {
  std::lock_guard<std::mutex> g(mu_);
  if (owner_fixed_ || owner_.empty() || prefix != owner_) return;
  log("owner " + owner_text_ + " is gone: the node is free");
  if (have_episode_ && started_ && !finished_) on_abort();
  have_episode_ = false;
  owner_.clear();
  owner_text_.clear();
}

const std::string& Node::pin_of(std::uint8_t role) const {
  static const std::string none;
  switch (role) {
    case wire::ROLE_PLANT:
      return pins_.plant;
    case wire::ROLE_REFERENCE:
      return pins_.reference;
    case wire::ROLE_CONTROLLER:
      return pins_.controller;
  }
  return none;
}

bool Node::from_peer(std::uint8_t role, const dds::SampleInfo& info, const char* topic,
                     std::int64_t step) {
  const std::string w = writer_prefix(info);
  auto what = [&] { return std::string(topic) + "(" + std::to_string(step) + ")"; };
  if (!pinned_) {
    for (const auto& u : unverified_)
      if (u.role == role && u.prefix == w) return true;
    if (unverified_.size() < 16) unverified_.push_back({role, w, writer_guid_text(info), what()});
    return true;
  }
  if (w == pin_of(role)) return true;
  ++forged_;
  on_forged("forged " + what() + " on " + lane_text() + " from writer " + writer_guid_text(info) +
            " (the " + role_name(role) + " pinned at the ready barrier is " + pin_of(role) + ")");
  return false;
}

bool Node::pinned_peer(std::uint8_t role, const dds::SampleInfo& info, const char* topic,
                       std::int64_t step) {
  if (pinned_ && writer_prefix(info) == pin_of(role)) return true;
  ++forged_;
  if (!forged_logged_) {
    forged_logged_ = true;
    log("ignored a forged " + std::string(topic) + "(" + std::to_string(step) + ") on " +
        lane_text() + " from writer " + writer_guid_text(info) + " (the " + role_name(role) +
        " pinned at the ready barrier is " + pin_of(role) + "); further ones are counted");
  }
  return false;
}

void Node::on_forged(const std::string& message) {
  log(message);
  send_ack(wire::ACK_ABORTED, key_, -1, 1, message);
  if (started_ && !finished_) on_abort();  // a paced plant's thread stops with the episode
  have_episode_ = false;
}

void Node::publish_status(std::uint8_t forced) {
  wire::LaneStatus s;
  {
    std::lock_guard<std::mutex> g(mu_);
    s.header(make_header(wrole_, EpisodeKey{opt_.lane, key_.nonce, key_.episode}, -1));
    s.state(forced == wire::LANE_STOPPING   ? wire::LANE_STOPPING
            : (have_episode_ && !finished_) ? wire::LANE_BUSY
                                            : wire::LANE_IDLE);
    s.counters(counters_now());
    auto h = s.header();
    h.flags(static_cast<std::uint32_t>(std::min<std::uint64_t>(forged_, 0xffffffffu)));
    s.header(h);
  }
  s.capabilities(wire::CAP_ZOH | wire::CAP_AFFINE | wire::CAP_LOCK_STEP | wire::CAP_TRACE |
                 wire::CAP_SENSOR_NOISE | wire::CAP_TORQUE_NOISE |
                 (role_ == NodeRole::plant ? wire::CAP_REAL_TIME : 0u));
  s.member_capacity(wire::MAX_MEMBERS);
  s.node_capacity(wire::MAX_NODES);
  s.pid(static_cast<std::int32_t>(getpid()));
  s.host(status_host(host_name()));
  s.version(safe_text(kVersion, 31));
  status_w_.write(s);
}

int run_node(NodeRole role, const NodeOptions& opt) {
  install_stop_handlers();
  clean_stale_shm();  // /dev/shm leftovers of killed processes
  std::unique_ptr<Node> n;
  switch (role) {
    case NodeRole::plant:
      n = make_plant_node(opt);
      break;
    case NodeRole::reference:
      n = make_reference_node(opt);
      break;
    case NodeRole::controller:
      n = make_controller_node(opt);
      break;
  }
  return n->run();
}

}  // namespace fjr
