#include "fjr/cosim/lane.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "fjr/core/version.hpp"
#include "fjr/cosim/shm_cleanup.hpp"
#include "fjr/cosim/wire_convert.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/reference/reference.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

const char* to_string(NodeRole r) {
  switch (r) {
    case NodeRole::plant:
      return "plant";
    case NodeRole::reference:
      return "reference";
    case NodeRole::controller:
      return "controller";
  }
  return "?";
}

namespace {

constexpr std::int64_t kMs = 1'000'000;
// First resend of a step's message. A round trip takes 0.05-0.2 ms (FAST_DDS_NOTES.md), so a
// step whose message was lost is repaired after about 2 ms (was 20 ms: at 10 % loss that made
// the R=10 episode several times slower). A spurious resend is harmless (duplicates are
// answered from the cache or ignored).
constexpr std::int64_t kResendFirstNs = 2 * kMs;
constexpr std::int64_t kResendMaxNs = 320 * kMs;    // backoff limit
constexpr std::int64_t kRefAheadSteps = 4 * 32;     // reference runs this far ahead
constexpr std::int64_t kRefRerequestNs = 50 * kMs;  // controller asks again for a late chunk
constexpr std::int64_t kStatusPeriodNs = 250 * kMs;
// The liveliness assertions (DATA of the builtin participant-message writer) are lost with
// the data under loss (4 in a row at 30 %: p = 0.8 % per 1 s lease, a false "plant lost" every
// two minutes or so of stepping; seen once in four R=10 runs). An expired plant liveliness
// therefore ends the episode only if no PlantState of the episode follows within this time.
constexpr std::int64_t kLivelinessGraceNs = 1000 * kMs;
constexpr int kTickMs = 5;
constexpr int kBusyTickMs = 1;  // while an episode runs: resends at millisecond resolution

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
      return "plant";
    case wire::ROLE_REFERENCE:
      return "reference";
    case wire::ROLE_CONTROLLER:
      return "controller";
    case wire::ROLE_CLIENT:
      return "client";
  }
  return "unknown role";
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::string secs(double s) {
  std::ostringstream o;
  o.precision(3);
  o << s;
  return o.str();
}

// ------------------------------------------------------------------------------ node base

class Node {
 public:
  Node(NodeRole role, const NodeOptions& opt)
      : opt_(opt),
        role_(role),
        wrole_(wire_role(role)),
        p_(opt.dds, std::string("fjr-") + to_string(role) + "-lane" + std::to_string(opt.lane),
           true),
        part_(lane_partition(opt.lane)),
        ack_w_(p_, topics::ack, part_, TopicClass::control),
        status_w_(p_, topics::status, kStatusPartition, TopicClass::status) {}
  virtual ~Node() = default;

  int run() {
    // Entities that deliver episodes are created last, once the derived node is complete.
    spec_r_ = std::make_unique<Reader<wire::EpisodeSpecPubSubType>>(
        p_, topics::spec, part_, TopicClass::control,
        [this](const wire::EpisodeSpec& s, const dds::SampleInfo&) { on_spec(s); });
    ctl_r_ = std::make_unique<Reader<wire::ControlPubSubType>>(
        p_, topics::control, part_, TopicClass::control,
        [this](const wire::Control& c, const dds::SampleInfo&) { on_control(c); });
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
    publish_status(wire::LANE_STOPPING);
    if (opt_.verbose) log("stopping");
    p_.close();  // deletes every entity before the members their listeners use
    return 0;
  }

 protected:
  virtual bool connected() const = 0;
  virtual std::string match_text() const = 0;
  virtual void on_new_episode(const wire::EpisodeSpec& w) = 0;  // may throw: refused
  virtual void on_start(std::int64_t now) = 0;
  virtual void tick(std::int64_t now) = 0;
  virtual void on_abort() {}

  void log(const std::string& m) const {
    std::cerr << "fjr-" << to_string(role_) << "[lane " << opt_.lane << "]: " << m << "\n";
  }

  // Common checks of a per-episode sample; counts and returns false when it is not ours.
  bool accept_header(const wire::MsgHeader& h) {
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

  void send_ack(std::uint8_t kind, const EpisodeKey& key, std::int64_t step, std::int64_t code,
                const std::string& detail) {
    wire::Ack a;
    a.header(make_header(wrole_, key, step));
    a.kind(kind);
    a.code(code);
    a.detail(detail.substr(0, 255));
    a.counters(cnt_);
    ack_w_.write(a);
  }

  void end_episode() { finished_ = true; }

  NodeOptions opt_;
  NodeRole role_;
  std::uint8_t wrole_;
  Participant p_;
  std::string part_;
  std::mutex mu_;
  wire::CounterSet cnt_;
  EpisodeKey key_{};
  bool have_episode_ = false, ready_sent_ = false, started_ = false, finished_ = false;
  bool shutdown_ = false;
  std::int64_t last_diag_ = 0;
  EpisodeSpec spec_;
  double step_timeout_s_ = 3.0;
  std::vector<std::uint32_t> trace_members_;
  int trace_every_ = 0;
  Writer<wire::AckPubSubType> ack_w_;
  Writer<wire::LaneStatusPubSubType> status_w_;

 private:
  void try_ready() {
    if (have_episode_ && !ready_sent_ && connected()) {
      send_ack(wire::ACK_READY, key_, -1, 0, "");
      ready_sent_ = true;
    }
  }

  void on_spec(const wire::EpisodeSpec& w) {
    std::lock_guard<std::mutex> g(mu_);
    ++cnt_.received();
    const auto& h = w.header();
    if (h.version() != kWireProtocolVersion) {
      ++cnt_.bad_version();
      return;
    }
    if (h.lane() != opt_.lane) {
      ++cnt_.foreign();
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
    } catch (const std::exception& e) {
      ++cnt_.malformed();
      send_ack(wire::ACK_REFUSED, k, -1, 0, std::string(to_string(role_)) + ": " + e.what());
      return;
    }
    if (have_episode_ && started_ && !finished_) on_abort();
    key_ = k;
    spec_ = s;
    step_timeout_s_ = w.step_timeout_s() > 0 ? w.step_timeout_s() : 3.0;
    trace_members_.assign(w.trace().members().begin(), w.trace().members().end());
    trace_every_ = static_cast<int>(w.trace().every());
    have_episode_ = true;
    ready_sent_ = started_ = finished_ = false;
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

  void on_control(const wire::Control& c) {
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
    if (c.kind() == wire::CONTROL_SHUTDOWN) {
      shutdown_ = true;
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
        } else {
          started_ = true;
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

  void publish_status(std::uint8_t forced) {
    wire::LaneStatus s;
    {
      std::lock_guard<std::mutex> g(mu_);
      s.header(make_header(wrole_, EpisodeKey{opt_.lane, key_.nonce, key_.episode}, -1));
      s.state(forced == wire::LANE_STOPPING   ? wire::LANE_STOPPING
              : (have_episode_ && !finished_) ? wire::LANE_BUSY
                                              : wire::LANE_IDLE);
      s.counters(cnt_);
    }
    s.capabilities(wire::CAP_ZOH | wire::CAP_AFFINE | wire::CAP_LOCK_STEP | wire::CAP_TRACE |
                   wire::CAP_SENSOR_NOISE | wire::CAP_TORQUE_NOISE);
    s.member_capacity(wire::MAX_MEMBERS);
    s.node_capacity(wire::MAX_NODES);
    s.pid(static_cast<std::int32_t>(getpid()));
    s.host(host_name().substr(0, 63));
    s.version(std::string(kVersion).substr(0, 31));
    status_w_.write(s);
  }

  std::unique_ptr<Reader<wire::EpisodeSpecPubSubType>> spec_r_;
  std::unique_ptr<Reader<wire::ControlPubSubType>> ctl_r_;
};

// ------------------------------------------------------------------------------ plant

class PlantNode final : public Node {
 public:
  explicit PlantNode(const NodeOptions& o)
      : Node(NodeRole::plant, o),
        state_w_(p_, topics::state, part_, TopicClass::step),
        cmd_r_(p_, topics::command, part_, TopicClass::step,
               [this](const wire::ControlCommand& c, const dds::SampleInfo&) { on_command(c); }) {}

 private:
  bool connected() const override { return state_w_.matched() >= 1 && cmd_r_.matched() >= 1; }
  std::string match_text() const override {
    return "state writer " + std::to_string(state_w_.matched()) + ", command reader " +
           std::to_string(cmd_r_.matched());
  }
  void on_new_episode(const wire::EpisodeSpec&) override {
    plant_ = std::make_unique<PlantRole>(spec_);
  }
  void on_start(std::int64_t now) override { publish(plant_->initial(), 0, now); }
  void publish(const PlantStateData& d, std::int64_t compute_ns, std::int64_t now) {
    to_wire(d, spec_.nodes, out_);
    out_.header(make_header(wire::ROLE_PLANT, key_, d.step));
    out_.compute_ns(compute_ns);
    state_w_.write(out_);
    last_send_ = last_progress_ = now;
    resend_ns_ = kResendFirstNs;
    if (d.step >= spec_.steps) end_episode();
  }
  void on_command(const wire::ControlCommand& c) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(c.header())) return;
    if (!started_) {
      ++cnt_.stale();
      return;
    }
    const std::int64_t k = c.header().step();
    const std::int64_t now_step = plant_->step();
    if (k == now_step - 1) {  // a resend: the controller missed PlantState(k+1)
      ++cnt_.duplicate();
      ++cnt_.resends();
      state_w_.write(out_);
      return;
    }
    if (finished_ || k != now_step) {
      ++cnt_.stale();
      return;
    }
    if (c.members().size() != spec_.members.size()) {
      ++cnt_.malformed();
      return;
    }
    CommandData cmd;
    try {
      cmd = from_wire(c);
    } catch (const WireError&) {
      ++cnt_.malformed();
      return;
    }
    // Non-finite inputs are counted here; PlantRole masks those members and never integrates them.
    for (const auto& m : c.members())
      if (count_nonfinite(m) > 0) ++cnt_.nonfinite();
    ++cnt_.accepted();
    const std::int64_t t0 = monotonic_ns();
    const PlantStateData& s = plant_->advance(cmd);
    const std::int64_t t1 = monotonic_ns();
    publish(s, t1 - t0, t1);
  }
  void tick(std::int64_t now) override {
    if (now - last_send_ > resend_ns_) {  // nobody answered PlantState(k): send it again
      state_w_.write(out_);
      ++cnt_.resends();
      last_send_ = now;
      resend_ns_ = std::min(2 * resend_ns_, kResendMaxNs);
    }
    if (static_cast<double>(now - last_progress_) * 1e-9 > step_timeout_s_) {
      log("no ControlCommand(" + std::to_string(plant_->step()) + ") for " + secs(step_timeout_s_) +
          " s: the episode is abandoned");
      have_episode_ = false;
    }
  }

  Writer<wire::PlantStatePubSubType> state_w_;
  Reader<wire::ControlCommandPubSubType> cmd_r_;
  std::unique_ptr<PlantRole> plant_;
  wire::PlantState out_;
  std::int64_t last_send_ = 0, last_progress_ = 0, resend_ns_ = kResendFirstNs;
};

// ------------------------------------------------------------------------------ reference

class ReferenceNode final : public Node {
 public:
  explicit ReferenceNode(const NodeOptions& o)
      : Node(NodeRole::reference, o),
        ref_w_(p_, topics::reference, part_, TopicClass::stream),
        ack_r_(p_, topics::ack, part_, TopicClass::control,
               [this](const wire::Ack& a, const dds::SampleInfo&) { on_ack(a); }) {}

 private:
  // The ack reader matches the ack writers of all three nodes of the lane, its own included
  // (which matches at once): only with 3 has the controller's progress path been discovered.
  bool connected() const override { return ref_w_.matched() >= 1 && ack_r_.matched() >= 3; }
  std::string match_text() const override {
    return "reference writer " + std::to_string(ref_w_.matched()) + ", ack reader " +
           std::to_string(ack_r_.matched());
  }
  void on_new_episode(const wire::EpisodeSpec&) override {
    ref_ = std::make_unique<ReferenceRole>(spec_);
    next_ = 0;
  }
  void on_start(std::int64_t now) override {
    last_progress_ = now;
    publish_upto(kRefAheadSteps - 1);
  }
  // ReferenceSample chunks for steps next_ .. min(last, N).
  void publish_upto(std::int64_t last) {
    last = std::min(last, spec_.steps);
    while (next_ <= last) {
      const std::int64_t n = std::min<std::int64_t>(kRefChunkSteps, spec_.steps + 1 - next_);
      out_.header(make_header(wire::ROLE_REFERENCE, key_, next_));
      out_.steps().resize(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i)
        to_wire(ref_->sample(next_ + i), spec_.nodes, out_.steps()[static_cast<std::size_t>(i)]);
      ref_w_.write(out_);
      next_ += n;
    }
    if (next_ > spec_.steps) end_episode();
  }
  void on_ack(const wire::Ack& a) {
    if (a.kind() != wire::ACK_PROGRESS || a.header().source_role() != wire::ROLE_CONTROLLER) return;
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(a.header())) return;
    if (!started_) {
      ++cnt_.stale();
      return;
    }
    ++cnt_.accepted();
    const std::int64_t k = a.header().step();
    last_progress_ = monotonic_ns();
    if (a.code() == 1 && k >= 0 && k < next_) {  // a chunk got lost: send again from k
      ++cnt_.resends();
      next_ = k;
      finished_ = false;
    }
    publish_upto(k + kRefAheadSteps - 1);
  }
  void tick(std::int64_t now) override {
    if (static_cast<double>(now - last_progress_) * 1e-9 > 2 * step_timeout_s_ + 5.0)
      have_episode_ = false;  // the controller is gone; go idle
  }

  Writer<wire::ReferenceSamplePubSubType> ref_w_;
  Reader<wire::AckPubSubType> ack_r_;
  std::unique_ptr<ReferenceRole> ref_;
  wire::ReferenceSample out_;
  std::int64_t next_ = 0, last_progress_ = 0;
};

// ------------------------------------------------------------------------------ controller

class ControllerNode final : public Node {
 public:
  explicit ControllerNode(const NodeOptions& o)
      : Node(NodeRole::controller, o),
        cmd_w_(p_, topics::command, part_, TopicClass::step),
        result_w_(p_, topics::result, part_, TopicClass::control),
        trace_w_(p_, topics::trace, part_, TopicClass::stream),
        state_r_(
            p_, topics::state, part_, TopicClass::step,
            [this](const wire::PlantState& s, const dds::SampleInfo&) { on_state(s); },
            [this](int alive, int not_alive_change) {
              std::lock_guard<std::mutex> g(mu_);
              if (alive == 0 && not_alive_change > 0) {
                if (plant_lost_at_ == 0) plant_lost_at_ = monotonic_ns();
              } else if (alive > 0) {
                plant_lost_at_ = 0;
              }
            }),
        ref_r_(p_, topics::reference, part_, TopicClass::stream,
               [this](const wire::ReferenceSample& r, const dds::SampleInfo&) { on_ref(r); }) {}

 private:
  bool connected() const override {
    return cmd_w_.matched() >= 1 && result_w_.matched() >= 1 && state_r_.matched() >= 1 &&
           ref_r_.matched() >= 1 &&
           (trace_members_.empty() || trace_every_ <= 0 || trace_w_.matched() >= 1);
  }
  std::string match_text() const override {
    return "command writer " + std::to_string(cmd_w_.matched()) + ", result writer " +
           std::to_string(result_w_.matched()) + ", state reader " +
           std::to_string(state_r_.matched()) + ", reference reader " +
           std::to_string(ref_r_.matched()) + ", trace writer " +
           std::to_string(trace_w_.matched());
  }
  void on_new_episode(const wire::EpisodeSpec&) override {
    ctl_ = std::make_unique<ControllerRole>(spec_);
    refs_.clear();
    pending_.reset();
    expect_ = 0;
    chunk_index_ = 0;
    plant_lost_at_ = 0;
    t_first_ = 0;
    episode_cnt_ = wire::CounterSet{};
    tbuf_.clear();
    if (!trace_members_.empty() && trace_every_ > 0) {
      for (auto m : trace_members_) tbuf_[m].reserve(kTraceChunkRows);
      ctl_->set_trace(
          [this](std::uint32_t m, const TraceRow& r) {  // inside on_state, under mu_
            auto it = tbuf_.find(m);
            if (it == tbuf_.end()) return;
            it->second.push_back(r);
            if (static_cast<int>(it->second.size()) >= kTraceChunkRows) flush_trace(m);
          },
          trace_members_, trace_every_);
    }
  }
  void on_start(std::int64_t now) override { last_progress_ = last_cmd_send_ = ref_wait_ = now; }
  void on_abort() override { end_episode(); }

  void on_ref(const wire::ReferenceSample& r) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(r.header())) return;
    if (finished_) {
      ++cnt_.stale();
      return;
    }
    for (const auto& st : r.steps()) {
      if (st.step() < expect_ || st.step() > spec_.steps || refs_.count(st.step())) {
        ++cnt_.duplicate();
        continue;
      }
      try {
        refs_.emplace(st.step(), from_wire(st));
      } catch (const WireError&) {
        ++cnt_.malformed();
      }
    }
    ++cnt_.accepted();
    try_step();
  }

  void on_state(const wire::PlantState& s) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(s.header())) return;
    plant_lost_at_ = 0;  // a state of this episode: the plant lives (its liveliness may lag)
    const std::int64_t k = s.header().step();
    if (finished_ || k < expect_ || (pending_ && pending_->step == k)) {
      ++cnt_.duplicate();
      ++episode_cnt_.duplicate();
      return;
    }
    if (k > expect_ || s.members().size() != spec_.members.size()) {
      ++cnt_.stale();
      ++episode_cnt_.stale();
      return;
    }
    try {
      pending_ = from_wire(s);
    } catch (const WireError&) {
      ++cnt_.malformed();
      ++episode_cnt_.malformed();
      return;
    }
    for (const auto& m : s.members())
      if (count_nonfinite(m) > 0) {
        ++cnt_.nonfinite();
        ++episode_cnt_.nonfinite();
      }
    ++cnt_.accepted();
    ++episode_cnt_.accepted();
    if (k == 0) t_first_ = monotonic_ns();
    ref_wait_ = monotonic_ns();
    try_step();
  }

  // Steps while PlantState(k) and ReferenceSample(k) are both there.
  void try_step() {
    while (!finished_ && pending_) {
      const std::int64_t k = pending_->step;
      auto it = refs_.find(k);
      if (it == refs_.end()) return;
      const std::int64_t t0 = monotonic_ns();
      const CommandData& c = ctl_->on_state(*pending_, it->second);
      pending_.reset();
      refs_.erase(refs_.begin(), std::next(it));
      expect_ = k + 1;
      if (k % kRefChunkSteps == 0) send_ack(wire::ACK_PROGRESS, key_, k, 0, "");
      if (ctl_->done()) {
        finish(Status::ok, "");
        return;
      }
      to_wire(c, cmd_out_);
      cmd_out_.header(make_header(wire::ROLE_CONTROLLER, key_, k));
      const std::int64_t t1 = monotonic_ns();
      cmd_out_.compute_ns(t1 - t0);
      cmd_w_.write(cmd_out_);
      last_progress_ = last_cmd_send_ = t1;
      resend_ns_ = kResendFirstNs;
    }
  }

  void flush_trace(std::uint32_t m) {
    auto& rows = tbuf_[m];
    if (rows.empty()) return;
    wire::TraceChunk ch;
    ch.header(make_header(wire::ROLE_CONTROLLER, key_, rows.front().step));
    ch.member(m);
    ch.chunk_index(chunk_index_++);
    ch.rows().resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) to_wire(rows[i], ch.rows()[i]);
    trace_w_.write(ch);
    rows.clear();
  }

  // Ends the episode: the role's results when it closed normally, else every member failed.
  void finish(Status failure, const std::string& reason) {
    for (auto& [m, rows] : tbuf_) flush_trace(m);
    wire::EpisodeResult r;
    r.header(make_header(wire::ROLE_CONTROLLER, key_, expect_ - 1));
    std::vector<MemberResult> res;
    if (failure == Status::ok) {
      res = ctl_->results();
    } else {
      res.assign(spec_.members.size(), MemberResult{});
      for (auto& m : res) {
        m.status = failure;
        m.reason = reason;
        m.J = m.J_e = m.int_du2 = m.u0 = std::numeric_limits<double>::quiet_NaN();
      }
    }
    Status worst = Status::ok;
    for (const auto& m : res)
      if (m.status != Status::ok && worst == Status::ok) worst = m.status;
    r.status(status_to_wire(failure != Status::ok ? failure : worst));
    r.reason(reason.substr(0, 255));
    r.members().resize(res.size());
    for (std::size_t m = 0; m < res.size(); ++m) to_wire(res[m], r.members()[m]);
    r.trace_chunks(chunk_index_);
    r.wall_ns(t_first_ ? monotonic_ns() - t_first_ : 0);
    r.steps_done(expect_);
    episode_cnt_.resends(resends_);
    r.counters(episode_cnt_);
    result_w_.write(r);
    end_episode();
    if (failure != Status::ok) log(reason);
  }

  void tick(std::int64_t now) override {
    const std::string lane = "lane " + std::to_string(opt_.lane);
    if (plant_lost_at_ != 0 && now - plant_lost_at_ > kLivelinessGraceNs) {
      finish(Status::peer_lost, "plant of " + lane +
                                    " lost (liveliness expired, then no PlantState "
                                    "for " +
                                    secs(kLivelinessGraceNs * 1e-9) +
                                    " s) while the controller "
                                    "waited for PlantState(" +
                                    std::to_string(expect_) + ")");
      return;
    }
    if (expect_ > 0 && !pending_ && now - last_cmd_send_ > resend_ns_) {
      cmd_w_.write(cmd_out_);  // PlantState(k+1) is late: send ControlCommand(k) again
      ++cnt_.resends();
      ++resends_;
      last_cmd_send_ = now;
      resend_ns_ = std::min(2 * resend_ns_, kResendMaxNs);
    }
    if (pending_ && !refs_.count(expect_) && now - ref_wait_ > kRefRerequestNs) {
      send_ack(wire::ACK_PROGRESS, key_, expect_, 1, "resend");
      ++cnt_.resends();
      ref_wait_ = now;
    }
    if (static_cast<double>(now - last_progress_) * 1e-9 > step_timeout_s_) {
      const std::string k = std::to_string(expect_);
      if (pending_) {
        finish(Status::peer_lost, "reference of " + lane + " sent no ReferenceSample(" + k +
                                      ") for " + secs(step_timeout_s_) + " s");
      } else {
        finish(Status::peer_lost, "plant of " + lane + " sent no PlantState(" + k + ") for " +
                                      secs(step_timeout_s_) + " s");
      }
    }
  }

  Writer<wire::ControlCommandPubSubType> cmd_w_;
  Writer<wire::EpisodeResultPubSubType> result_w_;
  Writer<wire::TraceChunkPubSubType> trace_w_;
  Reader<wire::PlantStatePubSubType> state_r_;
  Reader<wire::ReferenceSamplePubSubType> ref_r_;
  std::unique_ptr<ControllerRole> ctl_;
  std::map<std::int64_t, ReferenceData> refs_;
  std::optional<PlantStateData> pending_;
  std::int64_t expect_ = 0;
  wire::ControlCommand cmd_out_;
  std::map<std::uint32_t, std::vector<TraceRow>> tbuf_;
  std::uint32_t chunk_index_ = 0;
  std::int64_t last_progress_ = 0, last_cmd_send_ = 0, ref_wait_ = 0, t_first_ = 0;
  std::int64_t resend_ns_ = kResendFirstNs;
  std::uint64_t resends_ = 0;
  std::int64_t plant_lost_at_ = 0;  // when the plant's liveliness expired; 0: alive
  wire::CounterSet episode_cnt_;
};

}  // namespace

int run_node(NodeRole role, const NodeOptions& opt) {
  install_stop_handlers();
  clean_stale_shm();  // /dev/shm leftovers of killed processes
  std::unique_ptr<Node> n;
  switch (role) {
    case NodeRole::plant:
      n = std::make_unique<PlantNode>(opt);
      break;
    case NodeRole::reference:
      n = std::make_unique<ReferenceNode>(opt);
      break;
    case NodeRole::controller:
      n = std::make_unique<ControllerNode>(opt);
      break;
  }
  return n->run();
}

int node_main(NodeRole role, int argc, char** argv) {
  const std::string prog = std::string("fjr-") + to_string(role);
  NodeOptions o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw DdsError("flag " + a + ": expected a value");
        return argv[++i];
      };
      auto integer = [&](long lo, long hi) {
        const std::string v = value();
        std::size_t pos = 0;
        long x = 0;
        try {
          x = std::stol(v, &pos);
        } catch (...) {
          pos = 0;
        }
        if (pos != v.size() || x < lo || x > hi)
          throw DdsError("flag " + a + ": expected an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got '" + v + "'");
        return x;
      };
      if (a == "--lane")
        o.lane = static_cast<std::uint32_t>(integer(0, 1'000'000));
      else if (a == "--domain")
        o.dds.domain_id = static_cast<int>(integer(0, 232));
      else if (a == "--profile")
        o.dds.profile = value();
      else if (a == "--transport")
        o.dds.transport = parse_transport(value());
      else if (a == "--no-data-sharing")
        o.dds.data_sharing = false;
      else if (a == "--data-sharing")
        o.dds.data_sharing = true;
      else if (a == "--reliable-loop")
        o.dds.loop = LoopReliability::reliable;
      else if (a == "--drop-data-percent") {
        const std::string v = value();
        std::size_t pos = 0;
        double x = -1;
        try {
          x = std::stod(v, &pos);
        } catch (...) {
          pos = 0;
        }
        if (pos != v.size() || !(x >= 0 && x <= 100))
          throw DdsError("flag " + a + ": expected a number in [0, 100], got '" + v + "'");
        o.dds.drop_data_percent = x;
      } else if (a == "--verbose")
        o.verbose = true;
      else if (a == "--help" || a == "-h") {
        std::cout
            << "usage: " << prog << " [--lane N] [--domain D] [--profile FILE[#NAME]]"
            << " [--transport shm+udp|udp|shm] [--data-sharing|--no-data-sharing] [--reliable-loop]"
            << " [--drop-data-percent P]"
            << " [--verbose]\n";
        return 0;
      } else {
        throw DdsError("unknown flag '" + a + "'");
      }
    }
    return run_node(role, o);
  } catch (const DdsError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return 1;
  }
}

// ------------------------------------------------------------------------------ client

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
    result = r;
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
    chunks.clear();
    w.header(make_header(wire::ROLE_CLIENT, key, -1));
    w.pacing().mode(wire::PACING_LOCK_STEP);
    w.pacing().period_ns(0);
    w.trace().members().clear();
    if (sink && o.trace_every > 0)
      for (auto m : o.trace_members)
        if (m < B && w.trace().members().size() < wire::MAX_MEMBERS)
          w.trace().members().push_back(m);
    w.trace().every(w.trace().members().empty() ? 0u : static_cast<std::uint32_t>(o.trace_every));
    w.step_timeout_s(o.step_timeout_s);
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
      if (elapsed() > o.ready_timeout_s) {
        std::string missing;
        for (auto r : roles)
          if (!ready.count(r)) missing += std::string(missing.empty() ? "" : ", ") + role_name(r);
        return abort_with(Status::timeout, "no Ack(ready) from the " + missing + " of " + lane_s +
                                               " within " + secs(o.ready_timeout_s) + " s");
      }
      spec_w.write(w);
      cv.wait_for(lk, std::chrono::milliseconds(100));
    }
    const double ready_s = elapsed();
    if (o.progress) *o.progress << "fjr: " << lane_s << " ready in " << secs(ready_s) << " s\n";

    send_control(wire::CONTROL_START, "");
    auto last_start = std::chrono::steady_clock::now();
    std::int64_t last_step_seen = -1;
    std::int64_t last_change_ns = monotonic_ns();
    std::int64_t next_report = std::max<std::int64_t>(1, spec.steps / 10);
    while (!result) {
      cv.wait_for(lk, std::chrono::milliseconds(kTickMs * 2));
      if (result) break;
      if (std::string r = check(); !r.empty()) return abort_with(abort_status, r);
      const std::int64_t now = monotonic_ns();
      if (progress_step < 0 &&
          std::chrono::steady_clock::now() - last_start > std::chrono::milliseconds(200)) {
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
            static_cast<double>(now - it->second.first) * 1e-9 > o.status_loss_s) {
          return abort_with(Status::peer_lost, std::string(role_name(r)) + " of " + lane_s +
                                                   " (pid " + std::to_string(it->second.second) +
                                                   ") lost: no lane status for " +
                                                   secs(o.status_loss_s) + " s");
        }
      }
      if (static_cast<double>(now - last_change_ns) * 1e-9 > o.step_timeout_s + 2.0) {
        return abort_with(Status::timeout, "no progress on " + lane_s + " for " +
                                               secs(o.step_timeout_s + 2.0) + " s (last step " +
                                               std::to_string(last_step_seen) + ")");
      }
    }
    // The trace chunks of the episode (reliable; they may arrive just after the result).
    const std::uint32_t want = result->trace_chunks();
    const auto tdead = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (chunks.size() < want && std::chrono::steady_clock::now() < tdead)
      cv.wait_for(lk, std::chrono::milliseconds(10));
    EpisodeOutcome out;
    const wire::EpisodeResult r = *result;
    auto got = std::move(chunks);
    chunks.clear();
    lk.unlock();
    for (const auto& m : r.members()) out.members.push_back(from_wire(m));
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
