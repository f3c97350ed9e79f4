// The plant role as a lane node: PlantState(k) out, ControlCommand(k) in (lane.hpp).
#include <algorithm>

#include "fjr/cosim/node.hpp"
#include "fjr/cosim/resend_backoff.hpp"
#include "fjr/plant/plant_role.hpp"

namespace fjr {

namespace {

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

  Writer<wire::PlantStatePubSubType> state_w_;
  Reader<wire::ControlCommandPubSubType> cmd_r_;
  std::unique_ptr<PlantRole> plant_;
  wire::PlantState out_;
  std::int64_t last_progress_ = 0;
  ResendBackoff resend_;
};

}  // namespace

std::unique_ptr<Node> make_plant_node(const NodeOptions& o) {
  return std::make_unique<PlantNode>(o);
}

}  // namespace fjr
