#pragma once
// The ROS 2 mirror of a lock-step run (dds.ros2_mirror, `fjr run --ros2-mirror`; docs/ros2.md):
// every trace row of member 0 as four ROS 2 messages under a namespace, time-stamped with the
// simulated time t_k = k h:
//   <ns>/joint_states                sensor_msgs/JointState     link (x1, x2), motor (x3, x4, u)
//   <ns>/effort_controller/commands  std_msgs/Float64MultiArray [u]
//   <ns>/reference                   sensor_msgs/JointState     link position x_d
//   <ns>/errors                      std_msgs/Float64MultiArray [e1, e2, e3, e4]
// It only reads rows (it is fed from the launcher's trace sink), so it cannot change the run.
// The writers use ROS 2's default QoS (reliable, volatile, keep last 10); publish() paces
// itself on the acknowledgments of the reliable subscribers so that none of them loses a row
// to the depth of 10, each wait bounded.
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>

#include "fjr/core/trace_row.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/ros2/ros2.hpp"

namespace fjr::ros2 {

struct MirrorOptions {
  DdsOptions dds;  // the participant: transports and network as the run's, the ROS 2 domain
  std::string ns = kDefaultNamespace;
  std::int64_t h_ns = 1'000'000;  // the stamp of row k is k h_ns
  // Before the first row: wait until every topic has this many subscribers, at most wait_s.
  int subscribers = 0;
  double wait_s = 10;
};

struct MirrorStats {
  std::uint64_t rows = 0;
  // Acknowledgment waits that ran out during the rows (after kMaxAckTimeouts the pacing stops)
  // and at the end (a subscriber that already left is still matched until its lease ends).
  std::uint64_t ack_timeouts = 0;
  bool last_acknowledged = false;  // every subscriber acknowledged the last row
  int subscribers = 0;             // the fewest subscribers of one topic at the first row
  bool waited_out = false;         // fewer than MirrorOptions::subscribers within wait_s
};

class Mirror {
 public:
  // Creates the participant and the four writers at once, so that discovery runs while the
  // episode does. Throws DdsError.
  explicit Mirror(const MirrorOptions& o);
  ~Mirror();
  Mirror(const Mirror&) = delete;
  Mirror& operator=(const Mirror&) = delete;
  // One row (member 0). Never throws.
  void publish(const TraceRow& r);
  // Waits (bounded) for the last rows to be acknowledged, then returns the counts.
  MirrorStats finish();
  // "rt/fjr/joint_states, ..." on domain D: for the launcher's progress line.
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fjr::ros2
