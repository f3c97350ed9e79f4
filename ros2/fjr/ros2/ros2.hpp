#pragma once
// The ROS 2 wire convention (docs/ros2.md), as plain DDS on Fast DDS: no ROS 2 installation is
// needed, only its naming, its message types (idl/ros2_msgs.idl) and its QoS.
//  * ROS name /<namespace>/<name> is the DDS topic rt/<namespace>/<name>; no partitions.
//  * ROS type pkg/msg/Type is the DDS type pkg::msg::dds_::Type_ (fastddsgen names them so).
//  * plain CDR (XCDR1) with its 4-byte encapsulation header, as ROS 2 sends it.
//  * QoS: ROS 2's default profile (reliable, volatile, keep last 10) and its sensor-data
//    profile (best effort, volatile, keep last 5).
//  * domain: the scenario's dds.ros2.domain, else $ROS_DOMAIN_ID, else 0.
// The robot is two joints: "link" (x1, x2) and "motor" (x3, x4); the command is the motor
// effort u, as a ros2_control forward command controller takes it.
#include <cstdint>
#include <optional>
#include <string>

#include "fjr/core/ros2_namespace.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/dds/dds.hpp"
#include "ros2_msgs.h"
#include "ros2_msgsPubSubTypes.h"

namespace fjr::ros2 {

using JointState = sensor_msgs::msg::dds_::JointState_;
using JointStateType = sensor_msgs::msg::dds_::JointState_PubSubType;
using Float64MultiArray = std_msgs::msg::dds_::Float64MultiArray_;
using Float64MultiArrayType = std_msgs::msg::dds_::Float64MultiArray_PubSubType;
using Float64 = std_msgs::msg::dds_::Float64_;
using Float64Type = std_msgs::msg::dds_::Float64_PubSubType;

inline constexpr const char* kDefaultNamespace = "/fjr";
inline constexpr const char* kLinkJoint = "link";
inline constexpr const char* kMotorJoint = "motor";
// The ROS names under the namespace (docs/ros2.md, "Topics").
inline constexpr const char* kJointStates = "joint_states";             // JointState
inline constexpr const char* kCommands = "effort_controller/commands";  // Float64MultiArray
inline constexpr const char* kReference = "reference";                  // JointState
inline constexpr const char* kErrors = "errors";                        // Float64MultiArray
// The ROS type names (pkg/msg/Type) and their DDS names.
inline constexpr const char* kJointStateRosType = "sensor_msgs/msg/JointState";
inline constexpr const char* kFloat64MultiArrayRosType = "std_msgs/msg/Float64MultiArray";
std::string dds_type_name(const std::string& ros_type);  // "a/msg/B" -> "a::msg::dds_::B_"

// "/fjr" + "joint_states" -> "/fjr/joint_states"; "/" + "x" -> "/x".
std::string ros_name(const std::string& ns, const std::string& name);
// The DDS topic of a ROS name: "rt" + ros_name.
std::string dds_topic(const std::string& ns, const std::string& name);

// The ROS 2 domain: `given` (the scenario) when set, else $ROS_DOMAIN_ID (0..232), else 0.
// Throws InputError naming ROS_DOMAIN_ID for a value that is not an integer in 0..232.
int domain_id(std::optional<int> given);

// QoS profiles. Writer-side timing (heartbeats) is fjr's own and not part of the profile.
dds::DataWriterQos default_writer_qos();      // reliable, volatile, keep last 10
dds::DataWriterQos sensor_data_writer_qos();  // best effort, volatile, keep last 5
dds::DataReaderQos default_reader_qos();
dds::DataReaderQos sensor_data_reader_qos();
inline constexpr int kDefaultDepth = 10;
inline constexpr int kSensorDataDepth = 5;

// builtin_interfaces/Time of a time in integer nanoseconds (nanosec in 0..999999999, sec
// rounded down, so a negative time has sec < 0 and nanosec >= 0).
builtin_interfaces::msg::dds_::Time_ stamp_of(std::int64_t ns);

// The messages of one trace row (time stamp `ns`, frame "" as ros2_control's broadcaster).
//  joint_state: name [link, motor], position [x1, x3], velocity [x2, x4], effort [NaN, u]
//               (the link has no actuator; ros2_control leaves a missing interface NaN)
//  command:     data [u], an empty layout (what a forward command controller reads)
//  reference:   name [link], position [x_d], no velocity, no effort
//  errors:      data [e1, e2, e3, e4], one dimension labelled "e" (size 4, stride 4)
JointState joint_state_of(const TraceRow& r, std::int64_t ns);
Float64MultiArray command_of(const TraceRow& r);
JointState reference_of(const TraceRow& r, std::int64_t ns);
Float64MultiArray errors_of(const TraceRow& r);

// ---- A ROS 2 robot (fjr run --ros2-robot, fjr-plant --ros2; docs/ros2.md) ----
// The state x = (x1, x2, x3, x4) of a JointState: the position and velocity of the joint named
// kLinkJoint (x1, x2) and of kMotorJoint (x3, x4), wherever they are in the message; other
// joints are ignored. nullopt with `why` set when a joint, a position or a velocity is missing
// or not finite.
std::optional<Vec4> flexible_joint_state(const JointState& m, std::string* why);
// The time of a stamp in integer nanoseconds: sec 10^9 + nanosec.
std::int64_t ns_of(const builtin_interfaces::msg::dds_::Time_& t);

}  // namespace fjr::ros2

// The wire rules of the ROS 2 messages fjr reads (found by the Reader of dds/fjr/dds/dds.hpp by
// argument-dependent lookup): nullptr when the sample is well formed, else what is wrong.
namespace sensor_msgs::msg::dds_ {
const char* sample_defect(const JointState_& m);  // name and position/velocity lengths agree
}
namespace std_msgs::msg::dds_ {
const char* sample_defect(const Float64MultiArray_& m);  // data_offset inside the data
}
