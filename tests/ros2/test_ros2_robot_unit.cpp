// The DDS-free parts of the ROS 2 robots (docs/ros2.md, "Driving a ROS 2 robot"): the state of
// a JointState by joint name, the wire rules of the messages fjr reads, and J from measured
// samples by the trapezoid rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "fjr/lane/ros2_robot.hpp"
#include "fjr/ros2/ros2.hpp"

using namespace fjr;

namespace {
ros2::JointState state(std::vector<std::string> names, std::vector<double> p,
                       std::vector<double> v) {
  ros2::JointState m;
  m.name(names);
  m.position(p);
  m.velocity(v);
  return m;
}
}  // namespace

TEST(Ros2RobotState, JointsAreFoundByNameInAnyOrderAndOthersIgnored) {
  std::string why;
  const auto x = ros2::flexible_joint_state(
      state({"wrist", "motor", "link"}, {9, 3.0, 1.0}, {9, 4.0, 2.0}), &why);
  ASSERT_TRUE(x.has_value()) << why;
  EXPECT_EQ(*x, (Vec4{1.0, 2.0, 3.0, 4.0}));
}

TEST(Ros2RobotState, MissingJointOrNonFiniteValueIsRefusedNamingIt) {
  std::string why;
  EXPECT_FALSE(ros2::flexible_joint_state(state({"link"}, {1}, {2}), &why));
  EXPECT_NE(why.find("\"motor\""), std::string::npos) << why;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ros2::flexible_joint_state(state({"link", "motor"}, {1, 2}, {nan, 4}), &why));
  EXPECT_NE(why.find("\"link\""), std::string::npos) << why;
  EXPECT_FALSE(ros2::flexible_joint_state(state({"link", "motor"}, {}, {}), &why));
}

TEST(Ros2RobotState, SampleDefectsOfTheMessagesFjrReads) {
  EXPECT_EQ(sample_defect(state({"link", "motor"}, {1, 2}, {3, 4})), nullptr);
  EXPECT_NE(sample_defect(state({"link", "motor"}, {1}, {3, 4})), nullptr);
  EXPECT_NE(sample_defect(state({"link"}, {1}, {3, 4})), nullptr);
  ros2::Float64MultiArray c;
  c.data({1.5});
  EXPECT_EQ(sample_defect(c), nullptr);
  c.layout().data_offset(1);  // at the end: no value, but well formed
  EXPECT_EQ(sample_defect(c), nullptr);
  c.layout().data_offset(2);
  EXPECT_NE(sample_defect(c), nullptr);
}

TEST(Ros2RobotState, StampNanosecondsOfSecAndNanosec) {
  EXPECT_EQ(ros2::ns_of(ros2::stamp_of(7'000'000'001)), 7'000'000'001);
  EXPECT_EQ(ros2::ns_of(ros2::stamp_of(0)), 0);
}

// e1 = t (the rest 0), u = 1, u_ss = 0 on [0, 1]: the trapezoid gives J_e = Q1 (0 + 1)/2 per
// unit interval when sampled at 0 and 1, and exactly sum of (t_b - t_a)(e_a^2 + e_b^2)/2 in
// general; the input term R int (u - u_ss)^2 = R.
TEST(MeasuredCost, IsTheTrapezoidRuleOverTheSamples) {
  EpisodeSpec spec;
  spec.Q = {2, 0, 0, 0};
  spec.R = 10;
  MeasuredCost c(spec);
  const double ts[] = {0.0, 0.25, 0.5, 1.0};  // a gap: 0.5 -> 1.0 is one interval
  for (double t : ts) c.add(t, {t, 0, 0, 0}, 1.0, 0.0);
  const MemberResult r = c.result();
  const double Je =
      2 * (0.25 * (0 + 0.0625) / 2 + 0.25 * (0.0625 + 0.25) / 2 + 0.5 * (0.25 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(r.J_e, Je);
  EXPECT_DOUBLE_EQ(r.int_du2, 1.0);
  EXPECT_DOUBLE_EQ(r.J, Je + 10.0);
  EXPECT_EQ(r.u0, 1.0);
}

// The input held over [t_a, t_b] is u_a, against u_ss at both ends.
TEST(MeasuredCost, HeldInputIsTheCommandOfTheIntervalStart) {
  EpisodeSpec spec;
  spec.Q = {0, 0, 0, 0};
  spec.R = 1;
  MeasuredCost c(spec);
  c.add(0.0, {0, 0, 0, 0}, 2.0, 1.0);  // u_a = 2: (2-1)^2 at t_a, (2-0)^2 at t_b
  c.add(1.0, {0, 0, 0, 0}, 5.0, 0.0);  // u_b = 5 is not used on [0, 1]
  EXPECT_DOUBLE_EQ(c.result().int_du2, (1.0 + 4.0) / 2);
}
