// The plant role as a lane node: PlantState(k) out, ControlCommand(k) in (lane.hpp).
#include <algorithm>

#include "fjr/fmi/fmu_plant.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/realtime_plant.hpp"
#include "fjr/lane/resend_backoff.hpp"
#include "fjr/plant/plant_role.hpp"

namespace fjr {

namespace {

class PlantNode final : public Node {
 public:
  // The paced thread uses plant_, last_, rt_out_ and the writers: it is joined here, before any
  // member is destroyed (members go in reverse order of declaration, rt_ is declared first so
  // that a command still delivered by cmd_r_ while the members go never finds it destroyed).
  ~PlantNode() override { rt_.stop(); }
  explicit PlantNode(const NodeOptions& o)
      : Node(NodeRole::plant, o),
        state_w_(p_, topics::state, part_, TopicClass::step),
        result_w_(p_, topics::result_plant, part_,
                  record_writer_qos(TopicClass::control, p_.options())),
        cmd_r_(
            p_, topics::command, part_, TopicClass::step,
            [this](const wire::ControlCommand& c, const dds::SampleInfo& i) { on_command(c, i); }) {
    // An FMU plant is loaded and checked once, here: a bad one ends the node with exit 2.
    if (o.plant_fmu.enabled()) factory_ = fmi::fmu_plant_factory(o.plant_fmu);
  }

 private:
  bool connected() const override {
    return state_w_.matched() >= 1 + observers_ && cmd_r_.matched() >= 1 &&
           (!realtime() || result_w_.matched() >= 1);
  }
  bool realtime() const { return spec_.pacing.mode == PacingMode::realtime; }
  std::string match_text() const override {
    return "state writer " + std::to_string(state_w_.matched()) + ", command reader " +
           std::to_string(cmd_r_.matched());
  }
  void on_new_episode(const wire::EpisodeSpec&) override {
    rt_.stop();
    plant_.reset();
    // An FMU that cannot serve this episode (its nodes, its setup) throws: Node refuses the
    // episode with the message (ACK_REFUSED).
    plant_ = make_plant(factory_, spec_);
  }
  void on_start(std::int64_t now) override {
    if (realtime()) {
      start_realtime();
    } else {
      publish(plant_->initial(), 0, now);
    }
  }
  void on_abort() override { rt_.stop(); }

  // Real time (realtime_plant.hpp): the plant's own thread paces the steps; PlantState(k)
  // goes out at t0 + k h / rtf, the statistics in an EpisodeResult of the plant's own.
  void start_realtime() {
    RealTimePlant::Io io;
    const EpisodeKey key = key_;
    io.send_state = [this, key](std::int64_t k) {
      to_wire(k == 0 ? plant_->initial() : last_, spec_.nodes, rt_out_);
      rt_out_.header(make_header(wire::ROLE_PLANT, key, k));
      rt_out_.compute_ns(rt_compute_ns_);
      state_w_.write(rt_out_);
    };
    io.advance = [this](const CommandData& c) {
      const std::int64_t t0 = monotonic_ns();
      last_ = plant_->advance(c);
      rt_compute_ns_ = monotonic_ns() - t0;
    };
    io.finished = [this, key](const LoopResult& r) {
      wire::EpisodeResult w;
      w.header(make_header(wire::ROLE_PLANT, key, r.step));
      const bool ok = r.end == LoopEnd::done;
      w.status(status_to_wire(ok ? Status::ok : Status::deadline_missed));
      w.reason(safe_text(r.reason, 255));
      w.steps_done(r.timing.steps);
      w.wall_ns(r.timing.wall_ns);
      to_wire(r.timing, w.timing());
      result_w_.write(w);
      if (!r.timing.scheduling.warning.empty())
        log("scheduling of the paced thread: " + r.timing.scheduling.warning);
      if (!ok) log(r.reason);
    };
    EpisodeSpec spec = spec_;  // the scheduling comes from this node's flags, not the wire
    spec.pacing.scheduling = opt_.scheduling;
    spec.pacing.spin_ns = opt_.spin_ns;
    rt_.start(spec, std::move(io), static_cast<std::int64_t>(timeouts_.step_s * 1e9));
  }

  // PlantState(k) out; the episode ends with PlantState(N).
  void publish(const PlantStateData& d, std::int64_t compute_ns, std::int64_t now) {
    to_wire(d, spec_.nodes, out_);
    out_.header(make_header(wire::ROLE_PLANT, key_, d.step));
    out_.compute_ns(compute_ns);
    state_w_.write(out_);
    last_progress_ = now;
    resend_.sent(now);
    if (d.step >= spec_.steps) end_episode();
  }

  void on_command(const wire::ControlCommand& c, const dds::SampleInfo& info) {
    std::lock_guard<std::mutex> g(mu_);
    if (!accept_header(c.header())) return;
    if (!from_peer(wire::ROLE_CONTROLLER, info, "ControlCommand", c.header().step())) return;
    if (!started_) {
      ++cnt_.stale();
      return;
    }
    const std::int64_t k = c.header().step();
    if (realtime()) {  // the paced loop decides what is on time
      on_realtime_command(c, k);
      return;
    }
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
    if (!accept(c, cmd)) return;
    const std::int64_t t0 = monotonic_ns();
    const PlantStateData& s = plant_->advance(cmd);
    const std::int64_t t1 = monotonic_ns();
    publish(s, t1 - t0, t1);
  }

  void on_realtime_command(const wire::ControlCommand& c, std::int64_t k) {
    const std::int64_t arrival = monotonic_ns();
    // The middleware's receive thread that delivers the commands: the same policy, priority
    // and CPU as the paced thread (Fast DDS 2.9 has no thread settings of its own; realtime.md).
    if (opt_.scheduling.requested() && !sched_paced_only()) {
      std::string w;
      if (apply_scheduling_once_per_thread(opt_.scheduling, &w) && !w.empty())
        log("scheduling of the command receive thread: " + w);
    }
    if (finished_ || c.members().size() != spec_.members.size()) {
      ++cnt_.stale();
      return;
    }
    CommandData cmd;
    if (accept(c, cmd)) rt_.on_command(k, cmd, arrival);
  }

  // A command of the right step and size: decoded into cmd and counted (accepted, or
  // malformed: false). Non-finite inputs are counted here; PlantRole masks those members and
  // never integrates them.
  bool accept(const wire::ControlCommand& c, CommandData& cmd) {
    try {
      cmd = from_wire(c);
    } catch (const WireError&) {
      ++cnt_.malformed();
      return false;
    }
    for (const auto& m : c.members())
      if (count_nonfinite(m) > 0) ++cnt_.nonfinite();
    ++cnt_.accepted();
    return true;
  }

  void tick(std::int64_t now) override {
    if (realtime()) {  // the watchdog of the paced loop replaces the step timeout
      if (rt_.done()) end_episode();
      return;
    }
    if (resend_.due(now)) {  // nobody answered PlantState(k): send it again
      state_w_.write(out_);
      ++cnt_.resends();
      resend_.resent(now);
    }
    if (static_cast<double>(now - last_progress_) * 1e-9 > timeouts_.step_s) {
      log("no ControlCommand(" + std::to_string(plant_->step()) + ") for " +
          secs(timeouts_.step_s) + " s: the episode is abandoned");
      have_episode_ = false;
    }
  }

  RealTimePlant rt_;  // first: destroyed last (the destructor has joined its thread)
  Writer<wire::PlantStatePubSubType> state_w_;
  Writer<wire::EpisodeResultPubSubType> result_w_;
  Reader<wire::ControlCommandPubSubType> cmd_r_;
  wire::PlantState rt_out_;
  PlantStateData last_;
  std::int64_t rt_compute_ns_ = 0;
  PlantFactory factory_;  // empty: the built-in PlantRole
  std::unique_ptr<PlantStepper> plant_;
  wire::PlantState out_;
  std::int64_t last_progress_ = 0;
  ResendBackoff resend_;
};

}  // namespace

std::unique_ptr<Node> make_plant_node(const NodeOptions& o) {
  return std::make_unique<PlantNode>(o);
}

}  // namespace fjr
