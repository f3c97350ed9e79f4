// The controller role as a lane node: PlantState(k) and the reference window in,
// ControlCommand(k) out, then EpisodeResult and the trace chunks to the client (lane.hpp).
// The law is ControllerRole's; the metrics and the trace rows are the EpisodeObserver's, the
// same two classes in the same order as the in-process runner (runtime/runners.cpp).
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <thread>

#include "fjr/controller/controller_role.hpp"
#include "fjr/core/pacing.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/reference_window.hpp"
#include "fjr/lane/resend_backoff.hpp"
#include "fjr/lane/trace_chunker.hpp"
#include "fjr/runtime/episode_observer.hpp"

namespace fjr {

namespace {

// Step times the controller keeps per episode for EpisodeResult.step_median_ns (8 MiB at most).
constexpr std::int64_t kMaxStepSamples = std::int64_t{1} << 20;

class ControllerNode final : public Node {
 public:
  explicit ControllerNode(const NodeOptions& o)
      : Node(NodeRole::controller, o),
        cmd_w_(p_, topics::command, part_, TopicClass::step),
        result_w_(p_, topics::result_controller, part_,
                  record_writer_qos(TopicClass::control, p_.options())),
        // The whole episode's trace stays for a late recorder (--trace-history chunks).
        trace_w_(p_, topics::trace, part_,
                 record_writer_qos(TopicClass::stream, p_.options(),
                                   std::max(o.trace_history_chunks, kMinTraceHistoryChunks))),
        state_r_(
            p_, topics::state, part_, TopicClass::step,
            [this](const wire::PlantState& s, const dds::SampleInfo& i) { on_state(s, i); },
            [this](int alive, int not_alive_change) {
              std::lock_guard<std::mutex> g(mu_);
              if (alive == 0 && not_alive_change > 0) {
                if (plant_lost_at_ == 0) plant_lost_at_ = monotonic_ns();
              } else if (alive > 0) {
                plant_lost_at_ = 0;
              }
            }),
        ref_r_(p_, topics::reference, part_, TopicClass::stream,
               [this](const wire::ReferenceSample& r, const dds::SampleInfo& i) { on_ref(r, i); }),
        trace_(kTraceChunkRows,
               [this](std::uint32_t m, std::uint32_t index, const std::vector<TraceRow>& rows) {
                 send_trace(m, index, rows);
               }) {}

 private:
  bool connected() const override {
    return cmd_w_.matched() >= 1 + observers_ && result_w_.matched() >= 1 &&
           state_r_.matched() >= 1 && ref_r_.matched() >= 1 &&
           (trace_members_.empty() || trace_every_ <= 0 || trace_w_.matched() >= 1 + observers_);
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
    obs_ = std::make_unique<EpisodeObserver>(spec_);
    refs_.reset(spec_.steps);
    pending_.reset();
    expect_ = 0;
    plant_lost_at_ = 0;
    t_first_ = 0;
    t_last_state_ = 0;
    step_ns_.clear();
    step_ns_.reserve(static_cast<std::size_t>(std::min(spec_.steps, kMaxStepSamples)));
    episode_cnt_ = wire::CounterSet{};
    resends_ = 0;  // this episode's, not the node's lifetime's
    const bool traced = !trace_members_.empty() && trace_every_ > 0;
    trace_.reset(traced ? trace_members_ : std::vector<std::uint32_t>{});
    if (traced)
      obs_->set_trace(
          [this](std::uint32_t m, const TraceRow& r) { trace_.add(m, r); },  // under mu_
          trace_members_, trace_every_);
  }
  void on_start(std::int64_t now) override {
    last_progress_ = now;
    resend_.sent(now);
    refs_.waiting_from(now);
  }
  void on_abort() override { end_episode(); }
  // A forged PlantState or ReferenceSample: the episode's result says so.
  void on_forged(const std::string& message) override {
    if (!finished_) finish(Status::rejected, message);
  }

  void on_ref(const wire::ReferenceSample& r, const dds::SampleInfo& info) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(r.header())) return;
    if (!from_peer(wire::ROLE_REFERENCE, info, "ReferenceSample", r.header().step())) return;
    if (finished_) {
      ++cnt_.stale();
      return;
    }
    for (const auto& st : r.steps()) {
      if (!refs_.wants(st.step(), expect_)) {
        ++cnt_.duplicate();
        continue;
      }
      try {
        refs_.put(st.step(), from_wire(st));
      } catch (const WireError&) {
        ++cnt_.malformed();
      }
    }
    ++cnt_.accepted();
    try_step();
  }

  void on_state(const wire::PlantState& s, const dds::SampleInfo& info) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(s.header())) return;
    if (!from_peer(wire::ROLE_PLANT, info, "PlantState", s.header().step())) return;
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
    if (spec_.pacing.mode == PacingMode::realtime) raise_answer_thread();
    const std::int64_t now = monotonic_ns();
    if (k == 0) t_first_ = now;
    // One lock-step step: PlantState(k-1) to PlantState(k), the first kMaxStepSamples.
    if (t_last_state_ != 0 && static_cast<std::int64_t>(step_ns_.size()) < kMaxStepSamples)
      step_ns_.push_back(now - t_last_state_);
    t_last_state_ = now;
    refs_.waiting_from(now);
    try_step();
  }

  // Real time: the middleware's receive thread that delivers PlantState computes and sends
  // ControlCommand; it gets the requested policy, priority and CPU the first time it does
  // (Fast DDS 2.9 offers no thread settings; docs/realtime.md). Its state goes in the result.
  void raise_answer_thread() {
    thread_local bool raised = false;
    if (!opt_.scheduling.requested() || raised || sched_paced_only()) return;
    raised = true;
    sched_ = apply_scheduling(opt_.scheduling);  // and the memory lock, once per process
    if (!sched_.warning.empty())
      log("scheduling of the PlantState receive thread: " + sched_.warning);
  }

  // Steps while PlantState(k) and ReferenceSample(k) are both there.
  void try_step() {
    while (!finished_ && pending_) {
      const std::int64_t k = pending_->step;
      const ReferenceData* ref = refs_.find(k);
      if (!ref) return;
      const std::int64_t t0 = monotonic_ns();
      const CommandData& c = ctl_->on_state(*pending_, *ref);
      obs_->on_step(*pending_, *ref, c, ctl_->errors());
      pending_.reset();
      refs_.consume_through(k);
      expect_ = k + 1;
      if (k % kRefChunkSteps == 0) send_ack(wire::ACK_PROGRESS, key_, k, 0, "");
      if (ctl_->done()) {
        finish(Status::ok, "");
        return;
      }
      to_wire(c, cmd_out_);
      test_delay(k);
      cmd_out_.header(make_header(wire::ROLE_CONTROLLER, key_, k));
      const std::int64_t t1 = monotonic_ns();
      cmd_out_.compute_ns(t1 - t0);
      cmd_w_.write(cmd_out_);
      last_progress_ = t1;
      resend_.sent(t1);
    }
  }

  // Test hook (--test-delay-steps, --test-delay-us): ControlCommand(k) goes out late.
  void test_delay(std::int64_t k) const {
    if (opt_.test_delay_us > 0 &&
        std::find(opt_.test_delay_steps.begin(), opt_.test_delay_steps.end(), k) !=
            opt_.test_delay_steps.end())
      std::this_thread::sleep_for(std::chrono::microseconds(opt_.test_delay_us));
  }

  void send_trace(std::uint32_t m, std::uint32_t index, const std::vector<TraceRow>& rows) {
    wire::TraceChunk ch;
    ch.header(make_header(wire::ROLE_CONTROLLER, key_, rows.front().step));
    ch.member(m);
    ch.chunk_index(index);
    ch.rows().resize(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) to_wire(rows[i], ch.rows()[i]);
    trace_w_.write(ch);
  }

  // Ends the episode: the role's results when it closed normally, else every member failed.
  void finish(Status failure, const std::string& reason) {
    trace_.flush();
    wire::EpisodeResult r;
    r.header(make_header(wire::ROLE_CONTROLLER, key_, expect_ - 1));
    std::vector<MemberResult> res;
    if (failure == Status::ok) {
      res = obs_->results();
    } else {
      res.assign(spec_.members.size(), MemberResult::never_ran(failure, reason));
    }
    Status worst = Status::ok;
    for (const auto& m : res)
      if (m.status != Status::ok && worst == Status::ok) worst = m.status;
    r.status(status_to_wire(failure != Status::ok ? failure : worst));
    r.reason(safe_text(reason, 255));
    r.members().resize(res.size());
    for (std::size_t m = 0; m < res.size(); ++m) to_wire(res[m], r.members()[m]);
    r.trace_chunks(trace_.chunks());
    r.wall_ns(t_first_ ? monotonic_ns() - t_first_ : 0);
    r.steps_done(expect_);
    std::sort(step_ns_.begin(), step_ns_.end());
    r.step_median_ns(quantile(step_ns_, 0.5));
    r.step_p99_ns(quantile(step_ns_, 0.99));
    episode_cnt_.resends(resends_);
    r.counters(episode_cnt_);
    if (spec_.pacing.mode == PacingMode::realtime) to_wire(sched_, r.timing());
    result_w_.write(r);
    end_episode();
    if (failure != Status::ok) log(reason);
  }

  void tick(std::int64_t now) override {
    const std::string lane = lane_text();
    const auto grace_ns = static_cast<std::int64_t>(timeouts_.liveliness_grace_s * 1e9);
    if (plant_lost_at_ != 0 && now - plant_lost_at_ > grace_ns) {
      finish(Status::peer_lost,
             "plant of " + lane + " lost (liveliness expired, then no PlantState for " +
                 secs(timeouts_.liveliness_grace_s) +
                 " s) while the controller waited for PlantState(" + std::to_string(expect_) + ")");
      return;
    }
    if (expect_ > 0 && !pending_ && resend_.due(now)) {
      cmd_w_.write(cmd_out_);  // PlantState(k+1) is late: send ControlCommand(k) again
      ++cnt_.resends();
      ++resends_;
      resend_.resent(now);
    }
    if (refs_.rerequest_due(now, expect_, pending_.has_value())) {
      send_ack(wire::ACK_PROGRESS, key_, expect_, 1, "resend");
      ++cnt_.resends();
    }
    if (static_cast<double>(now - last_progress_) * 1e-9 > timeouts_.step_s) {
      const std::string k = std::to_string(expect_);
      if (pending_) {
        finish(Status::peer_lost, "reference of " + lane + " sent no ReferenceSample(" + k +
                                      ") for " + secs(timeouts_.step_s) + " s");
      } else {
        finish(Status::peer_lost, "plant of " + lane + " sent no PlantState(" + k + ") for " +
                                      secs(timeouts_.step_s) + " s");
      }
    }
  }

  Writer<wire::ControlCommandPubSubType> cmd_w_;
  Writer<wire::EpisodeResultPubSubType> result_w_;
  Writer<wire::TraceChunkPubSubType> trace_w_;
  Reader<wire::PlantStatePubSubType> state_r_;
  SchedulingReport sched_;  // the answering thread's, once raised
  Reader<wire::ReferenceSamplePubSubType> ref_r_;
  std::unique_ptr<ControllerRole> ctl_;
  std::unique_ptr<EpisodeObserver> obs_;
  ReferenceWindow refs_;
  TraceChunker trace_;
  std::optional<PlantStateData> pending_;
  std::int64_t expect_ = 0;
  wire::ControlCommand cmd_out_;
  std::int64_t last_progress_ = 0, t_first_ = 0, t_last_state_ = 0;
  std::vector<std::int64_t> step_ns_;  // PlantState(k-1) to PlantState(k), this episode
  ResendBackoff resend_;
  std::uint64_t resends_ = 0;
  std::int64_t plant_lost_at_ = 0;  // when the plant's liveliness expired; 0: alive
  wire::CounterSet episode_cnt_;
};

}  // namespace

std::unique_ptr<Node> make_controller_node(const NodeOptions& o) {
  return std::make_unique<ControllerNode>(o);
}

}  // namespace fjr
