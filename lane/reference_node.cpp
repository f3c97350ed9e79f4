// The reference role as a lane node: ReferenceSample chunks streamed ahead of the controller,
// paced by its Ack(progress) (lane.hpp).
#include <algorithm>

#include "fjr/lane/node.hpp"
#include "fjr/reference/reference.hpp"

namespace fjr {

namespace {

constexpr std::int64_t kRefAheadSteps = 4 * kRefChunkSteps;  // reference runs this far ahead

class ReferenceNode final : public Node {
 public:
  explicit ReferenceNode(const NodeOptions& o)
      : Node(NodeRole::reference, o),
        ref_w_(p_, topics::reference, part_, TopicClass::stream),
        ack_r_(p_, topics::ack_controller, part_, TopicClass::control,
               [this](const wire::Ack& a, const dds::SampleInfo& i) { on_ack(a, i); }) {}

 private:
  // The ack reader is on the controller's own ack topic: matched, the controller's progress path
  // has been discovered.
  bool connected() const override { return ref_w_.matched() >= 1 && ack_r_.matched() >= 1; }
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
  void on_ack(const wire::Ack& a, const dds::SampleInfo& info) {
    // The controller's topic: a sample naming another role is malformed.
    if (a.header().source_role() != wire::ROLE_CONTROLLER) {
      std::lock_guard<std::mutex> g(mu_);
      ++cnt_.received();
      ++cnt_.malformed();
      return;
    }
    if (a.kind() != wire::ACK_PROGRESS) return;
    std::lock_guard<std::mutex> g(mu_);
    // Real time: the thread that streams the chunks writes to the controller's shared-memory
    // port, as the plant does; the same scheduling (docs/realtime.md).
    if (spec_.pacing.mode == PacingMode::realtime && opt_.scheduling.requested() &&
        !sched_paced_only()) {
      std::string w;
      if (apply_scheduling_once_per_thread(opt_.scheduling, &w) && !w.empty())
        log("scheduling of the Ack receive thread: " + w);
    }
    if (!accept_header(a.header())) return;
    if (!started_) {
      ++cnt_.stale();
      return;
    }
    // A progress ack of another writer is counted and ignored (Node::pinned_peer).
    if (!pinned_peer(wire::ROLE_CONTROLLER, info, "Ack(progress)", a.header().step())) return;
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
    if (static_cast<double>(now - last_progress_) * 1e-9 > timeouts_.reference_idle_s())
      have_episode_ = false;  // the controller is gone; go idle
  }

  Writer<wire::ReferenceSamplePubSubType> ref_w_;
  Reader<wire::AckPubSubType> ack_r_;
  std::unique_ptr<ReferenceRole> ref_;
  wire::ReferenceSample out_;
  std::int64_t next_ = 0, last_progress_ = 0;
};

}  // namespace

std::unique_ptr<Node> make_reference_node(const NodeOptions& o) {
  return std::make_unique<ReferenceNode>(o);
}

}  // namespace fjr
