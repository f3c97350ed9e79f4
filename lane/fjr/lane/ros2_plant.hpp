#pragma once
// fjr's plant as a robot that speaks ROS 2 (`fjr-plant --ros2 [NS] --scenario FILE`;
// docs/ros2.md, "fjr's plant as a ROS 2 robot"): eq. (1) of member 0 of the scenario, paced
// in wall-clock time by the real-time plant (lane/fjr/lane/realtime_plant.hpp), speaking only
// ROS 2 topics, as a ros2_control robot with a joint state broadcaster and an effort forward
// command controller does:
//  * step k at t_0 + k h / rtf: sensor_msgs/JointState on <NS>/joint_states (ROS 2's default
//    QoS: reliable, keep last 10), stamp t_k = k h (the simulated time), name [link, motor],
//    position [x1, x3], velocity [x2, x4] (the measured state), effort [NaN, u applied];
//  * std_msgs/Float64MultiArray on <NS>/effort_controller/commands: data[0] is u. The first
//    one that arrives after JointState(k) and within pacing.deadline is applied over
//    [t_k, t_k+1] (zero-order hold); none: the command applied before is held (a miss);
//    none for pacing.watchdog: the safe torque, and the run ends (exit code 5);
//  * step 0 waits up to start_timeout for the first command; t_0 is its arrival.
// Before step 0 the plant waits until a subscriber of the states and a publisher of the
// commands are matched, so that JointState(0) is not sent to nobody.
#include <cstdint>
#include <ostream>
#include <string>

#include "fjr/core/realtime_start.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/dds/dds.hpp"

namespace fjr {

struct Ros2PlantOptions {
  DdsOptions dds;                                          // domain_id: the ROS 2 domain
  std::string ns = "/fjr";                                 // the robot's ROS 2 namespace
  std::int64_t start_timeout_ns = kDefaultStartTimeoutNs;  // matching, then the first command
};

// Runs one episode; the last line on `log` says what happened. Returns the exit code: 0 when
// every step ran, 5 (deadline_missed) when the watchdog ended it, 3 (peer_lost) when no
// controller matched, 130/143 after a signal. Throws DdsError when the participant fails.
int run_ros2_plant(const EpisodeSpec& spec, const Ros2PlantOptions& o, std::ostream& log);

}  // namespace fjr
