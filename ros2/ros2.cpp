#include "fjr/ros2/ros2.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "fjr/core/input_error.hpp"
#include "fjr/core/text.hpp"

namespace fjr::ros2 {

namespace {

eprosima::fastrtps::Duration_t ms(int v) {
  return eprosima::fastrtps::Duration_t(0, static_cast<std::uint32_t>(v) * 1'000'000u);
}

template <class Q>
void ros2_common(Q& q, int depth) {
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.resource_limits().max_samples = depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = depth;
  q.data_sharing().off();  // plain transports only, as every ROS 2 middleware can read
}

}  // namespace

std::string dds_type_name(const std::string& ros_type) {
  const auto a = ros_type.find('/');
  const auto b = ros_type.rfind('/');
  if (a == std::string::npos || b == a) return ros_type;
  return ros_type.substr(0, a) + "::" + ros_type.substr(a + 1, b - a - 1) +
         "::dds_::" + ros_type.substr(b + 1) + "_";
}

std::string ros_name(const std::string& ns, const std::string& name) {
  return (ns == "/" ? std::string() : ns) + "/" + name;
}

std::string dds_topic(const std::string& ns, const std::string& name) {
  return "rt" + ros_name(ns, name);
}

int domain_id(std::optional<int> given) {
  if (given) return *given;
  const char* e = std::getenv("ROS_DOMAIN_ID");
  if (!e || !*e) return 0;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(e, &end, 10);
  if (errno != 0 || *end != '\0' || v < 0 || v > 232)
    throw InputError("environment", "ROS_DOMAIN_ID", "an integer 0..232 (the ROS 2 domain)",
                     "\"" + safe_text(e, 64) + "\"");
  return static_cast<int>(v);
}

dds::DataWriterQos default_writer_qos() {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  ros2_common(q, kDefaultDepth);
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = ms(100);
  // fjr's own writer timing, not part of what a reader sees: heartbeats every 2 ms and no NACK
  // delay. A subscriber acknowledges on a heartbeat, and the mirror waits for that every 9 rows
  // (mirror.cpp): with 10 ms the paper run's 7001 rows took 7.8 s to acknowledge.
  auto& t = q.reliable_writer_qos().times;
  t.heartbeatPeriod = ms(2);
  t.nackResponseDelay = ms(0);
  t.nackSupressionDuration = ms(0);
  t.initialHeartbeatDelay = ms(1);
  return q;
}

dds::DataWriterQos sensor_data_writer_qos() {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  ros2_common(q, kSensorDataDepth);
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  return q;
}

dds::DataReaderQos default_reader_qos() {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  ros2_common(q, kDefaultDepth);
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  return q;
}

dds::DataReaderQos sensor_data_reader_qos() {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  ros2_common(q, kSensorDataDepth);
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  return q;
}

builtin_interfaces::msg::dds_::Time_ stamp_of(std::int64_t ns) {
  std::int64_t sec = ns / 1'000'000'000;
  std::int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  builtin_interfaces::msg::dds_::Time_ t;
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(rem));
  return t;
}

JointState joint_state_of(const TraceRow& r, std::int64_t ns) {
  JointState m;
  m.header().stamp(stamp_of(ns));
  m.name({kLinkJoint, kMotorJoint});
  m.position({r.x[0], r.x[2]});
  m.velocity({r.x[1], r.x[3]});
  m.effort({std::numeric_limits<double>::quiet_NaN(), r.u});
  return m;
}

Float64MultiArray command_of(const TraceRow& r) {
  Float64MultiArray m;
  m.layout().data_offset(0);
  m.data({r.u});
  return m;
}

JointState reference_of(const TraceRow& r, std::int64_t ns) {
  JointState m;
  m.header().stamp(stamp_of(ns));
  m.name({kLinkJoint});
  m.position({r.xd});
  return m;
}

Float64MultiArray errors_of(const TraceRow& r) {
  Float64MultiArray m;
  std_msgs::msg::dds_::MultiArrayDimension_ d;
  d.label("e");
  d.size(4);
  d.stride(4);
  m.layout().dim({d});
  m.layout().data_offset(0);
  m.data({r.e[0], r.e[1], r.e[2], r.e[3]});
  return m;
}

std::optional<Vec4> flexible_joint_state(const JointState& m, std::string* why) {
  Vec4 x{};
  for (const auto& [joint, at] : {std::pair{kLinkJoint, 0}, std::pair{kMotorJoint, 2}}) {
    const auto& names = m.name();
    const auto it = std::find(names.begin(), names.end(), joint);
    const auto i = static_cast<std::size_t>(it - names.begin());
    if (it == names.end()) {
      if (why) *why = std::string("no joint \"") + joint + "\"";
      return std::nullopt;
    }
    if (i >= m.position().size() || i >= m.velocity().size() || !std::isfinite(m.position()[i]) ||
        !std::isfinite(m.velocity()[i])) {
      if (why) *why = std::string("joint \"") + joint + "\" has no finite position and velocity";
      return std::nullopt;
    }
    x[static_cast<std::size_t>(at)] = m.position()[i];
    x[static_cast<std::size_t>(at) + 1] = m.velocity()[i];
  }
  return x;
}

std::int64_t ns_of(const builtin_interfaces::msg::dds_::Time_& t) {
  return std::int64_t{t.sec()} * 1'000'000'000 + std::int64_t{t.nanosec()};
}

}  // namespace fjr::ros2

namespace sensor_msgs::msg::dds_ {
const char* sample_defect(const JointState_& m) {
  const std::size_t n = m.name().size();
  if (!m.position().empty() && m.position().size() != n)
    return "position and name differ in length";
  if (!m.velocity().empty() && m.velocity().size() != n)
    return "velocity and name differ in length";
  if (m.header().stamp().nanosec() >= 1'000'000'000u) return "stamp nanosec not below 10^9";
  return nullptr;
}
}  // namespace sensor_msgs::msg::dds_

namespace std_msgs::msg::dds_ {
const char* sample_defect(const Float64MultiArray_& m) {
  if (m.layout().data_offset() > m.data().size()) return "data_offset past the data";
  return nullptr;
}
}  // namespace std_msgs::msg::dds_
