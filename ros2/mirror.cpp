#include "fjr/ros2/mirror.hpp"

#include <chrono>
#include <thread>

namespace fjr::ros2 {

namespace {
constexpr int kMaxAckTimeouts = 3;     // then the pacing stops: a stuck subscriber never stalls
constexpr std::int32_t kAckWaitS = 1;  // one acknowledgment wait at most
}  // namespace

struct Mirror::Impl {
  MirrorOptions o;
  Participant p;
  Writer<JointStateType> joints;
  Writer<Float64MultiArrayType> commands;
  Writer<JointStateType> reference;
  Writer<Float64MultiArrayType> errors;
  MirrorStats stats;
  bool first = true;
  int since_ack = 0;

  explicit Impl(const MirrorOptions& opt)
      : o(opt),
        p(opt.dds, "fjr-ros2-mirror", true),
        joints(p, dds_topic(o.ns, kJointStates).c_str(), "", default_writer_qos()),
        commands(p, dds_topic(o.ns, kCommands).c_str(), "", default_writer_qos()),
        reference(p, dds_topic(o.ns, kReference).c_str(), "", default_writer_qos()),
        errors(p, dds_topic(o.ns, kErrors).c_str(), "", default_writer_qos()) {
    p.enable();
  }

  int fewest() const {
    return std::min(std::min(joints.matched(), commands.matched()),
                    std::min(reference.matched(), errors.matched()));
  }

  void wait_subscribers() {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
    while (fewest() < o.subscribers && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stats.subscribers = fewest();
    stats.waited_out = stats.subscribers < o.subscribers;
  }

  // At most kAckWaitS in all: the first writer whose wait runs out ends it (a subscriber that
  // left without saying so is only dropped when its lease ends).
  bool wait_acks() {
    since_ack = 0;
    if (stats.ack_timeouts >= kMaxAckTimeouts) return false;
    const eprosima::fastrtps::Duration_t d(kAckWaitS, 0);
    for (dds::DataWriter* w : {joints.get(), commands.get(), reference.get(), errors.get()})
      if (w->wait_for_acknowledgments(d) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        ++stats.ack_timeouts;
        return false;
      }
    return true;
  }
};

Mirror::Mirror(const MirrorOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Mirror::~Mirror() = default;

void Mirror::publish(const TraceRow& r) {
  Impl& m = *impl_;
  try {
    if (m.first) {
      m.first = false;
      m.wait_subscribers();
    }
    // A reliable writer of depth 10 drops its oldest sample on the 11th write whether or not
    // it was acknowledged: wait before the history is full.
    if (m.since_ack >= kDefaultDepth - 1) m.wait_acks();
    const std::int64_t ns = r.step * m.o.h_ns;
    JointState js = joint_state_of(r, ns);
    Float64MultiArray cmd = command_of(r);
    JointState ref = reference_of(r, ns);
    Float64MultiArray err = errors_of(r);
    m.joints.write(js);
    m.commands.write(cmd);
    m.reference.write(ref);
    m.errors.write(err);
    ++m.since_ack;
    ++m.stats.rows;
  } catch (...) {
    // The mirror never ends a run.
  }
}

MirrorStats Mirror::finish() {
  try {
    const std::uint64_t before = impl_->stats.ack_timeouts;
    impl_->stats.last_acknowledged = impl_->wait_acks() && impl_->stats.ack_timeouts == before;
  } catch (...) {
  }
  return impl_->stats;
}

std::string Mirror::describe() const {
  const auto& o = impl_->o;
  return dds_topic(o.ns, kJointStates) + ", " + dds_topic(o.ns, kCommands) + ", " +
         dds_topic(o.ns, kReference) + ", " + dds_topic(o.ns, kErrors) + " on ROS 2 domain " +
         std::to_string(o.dds.domain_id);
}

}  // namespace fjr::ros2
