#pragma once
// fjr's controller against a robot that speaks ROS 2 (`fjr run SCENARIO --ros2-robot [NS]`;
// docs/ros2.md, "Driving a ROS 2 robot"). The robot owns the clock, as a ros2_control robot
// does: it publishes sensor_msgs/JointState on <NS>/joint_states at its rate and applies the
// latest std_msgs/Float64MultiArray it got on <NS>/effort_controller/commands. fjr cannot take
// part in a lock step with it, so this is a paced loop on the robot's samples:
//  * a JointState with stamp s is step k = round((s - s_0) / h), s_0 the first one's stamp;
//    its state is x = (link position, link velocity, motor position, motor velocity);
//  * on each JointState of a step later than the last, the law runs at once on that measured
//    state and the reference at t_k = k h (zero-order hold: the robot holds u until the next
//    command) and u_k is published; steps that never came are misses (the robot held);
//  * no JointState for the watchdog (pacing.watchdog, default 10 h): the safe torque is
//    published and the run ends peer_lost naming the topic; after step N = T / h the safe
//    torque is published too, so the robot is not left with the last command;
//  * J from the measured samples by the composite trapezoid rule (MeasuredCost below).
// Member 0 of the episode only (one robot).
#include <cstdint>
#include <ostream>
#include <string>

#include "fjr/controller/backstepping.hpp"
#include "fjr/core/realtime_start.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/runtime/episode_observer.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

struct Ros2RobotOptions {
  DdsOptions dds;                                          // domain_id: the ROS 2 domain
  std::string ns = "/fjr";                                 // the robot's ROS 2 namespace
  std::int64_t start_timeout_ns = kDefaultStartTimeoutNs;  // for the first JointState
};

// J = int e^T Q e + R (u - u_ss)^2 dt over the measured samples, by the composite trapezoid
// rule between consecutive samples t_a < t_b (a gap of missed steps is one interval):
//   (t_b - t_a)/2 [e_a^T Q e_a + e_b^T Q e_b] + R (t_b - t_a)/2 [(u_a - u_ss,a)^2 + (u_a -
//   u_ss,b)^2]
// with e at the measured states and u_a the command held over [t_a, t_b]. Tube times and
// max |e| after settling from the same samples (MetricsAccumulator).
class MeasuredCost {
 public:
  MeasuredCost(const EpisodeSpec& spec);
  void add(double t, const Vec4& e, double u, double uss);
  MemberResult result() const { return acc_.result(); }

 private:
  Vec4 Q_;
  MetricsAccumulator acc_;
  bool have_ = false;
  double t_ = 0, eQe_ = 0, u_ = 0, prev_uss_ = 0;
};

// Runs member 0 of `spec` against the robot; rows of the trace go to `sink` every
// `trace_every` steps. Progress lines on `log`. Throws DdsError when the participant fails.
EpisodeOutcome run_ros2_robot(const EpisodeSpec& spec, const Ros2RobotOptions& o,
                              const TraceSink& sink, int trace_every, std::ostream& log);

}  // namespace fjr
