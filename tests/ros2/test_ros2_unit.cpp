// The ROS 2 module's pure parts (docs/ros2.md): names, the domain, stamps, the messages of a
// trace row, CRC-32 and the MCAP writer's framing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fjr/core/input_error.hpp"
#include "fjr/ros2/mcap.hpp"
#include "fjr/ros2/ros2.hpp"

using namespace fjr;

TEST(Ros2Names, TopicsAndTypesFollowRos2) {
  EXPECT_EQ(ros2::dds_topic("/fjr", "joint_states"), "rt/fjr/joint_states");
  EXPECT_EQ(ros2::dds_topic("/", "joint_states"), "rt/joint_states");
  EXPECT_EQ(ros2::dds_topic("/a/b", "effort_controller/commands"),
            "rt/a/b/effort_controller/commands");
  EXPECT_EQ(ros2::ros_name("/fjr", "errors"), "/fjr/errors");
  EXPECT_EQ(ros2::dds_type_name("sensor_msgs/msg/JointState"),
            "sensor_msgs::msg::dds_::JointState_");
  // The generated type support carries the same names.
  ros2::JointStateType js;
  ros2::Float64MultiArrayType fa;
  EXPECT_STREQ(js.getName(), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_STREQ(fa.getName(), "std_msgs::msg::dds_::Float64MultiArray_");
}

TEST(Ros2Names, NamespaceRules) {
  for (const char* ok : {"/", "/fjr", "/a/b_c", "/A1/x"})
    EXPECT_EQ(ros2::namespace_problem(ok), "") << ok;
  for (const char* bad : {"", "fjr", "/fjr/", "//x", "/a//b", "/1a", "/a-b", "/a b"})
    EXPECT_NE(ros2::namespace_problem(bad), "") << bad;
}

TEST(Ros2Domain, ScenarioThenEnvironmentThenZero) {
  ::unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(ros2::domain_id(std::nullopt), 0);
  ::setenv("ROS_DOMAIN_ID", "17", 1);
  EXPECT_EQ(ros2::domain_id(std::nullopt), 17);
  EXPECT_EQ(ros2::domain_id(5), 5);
  for (const char* bad : {"abc", "-1", "233", "7x"}) {
    ::setenv("ROS_DOMAIN_ID", bad, 1);
    EXPECT_THROW(ros2::domain_id(std::nullopt), InputError) << bad;
  }
  ::unsetenv("ROS_DOMAIN_ID");
}

TEST(Ros2Messages, StampsAndRowContents) {
  auto t = ros2::stamp_of(7'000'000'001);
  EXPECT_EQ(t.sec(), 7);
  EXPECT_EQ(t.nanosec(), 1u);
  t = ros2::stamp_of(-1);
  EXPECT_EQ(t.sec(), -1);
  EXPECT_EQ(t.nanosec(), 999'999'999u);
  TraceRow r;
  r.step = 3;
  r.x = {1, 2, 3, 4};
  r.xd = 5;
  r.e = {6, 7, 8, 9};
  r.u = 10;
  const auto js = ros2::joint_state_of(r, 3'000'000);
  EXPECT_EQ(js.name(), (std::vector<std::string>{"link", "motor"}));
  EXPECT_EQ(js.position(), (std::vector<double>{1, 3}));
  EXPECT_EQ(js.velocity(), (std::vector<double>{2, 4}));
  ASSERT_EQ(js.effort().size(), 2u);
  EXPECT_TRUE(std::isnan(js.effort()[0]));
  EXPECT_EQ(js.effort()[1], 10);
  EXPECT_EQ(js.header().stamp().nanosec(), 3'000'000u);
  EXPECT_EQ(ros2::command_of(r).data(), (std::vector<double>{10}));
  EXPECT_EQ(ros2::reference_of(r, 0).position(), (std::vector<double>{5}));
  const auto e = ros2::errors_of(r);
  EXPECT_EQ(e.data(), (std::vector<double>{6, 7, 8, 9}));
  ASSERT_EQ(e.layout().dim().size(), 1u);
  EXPECT_EQ(e.layout().dim()[0].label(), "e");
}

TEST(Mcap, Crc32IsTheIsoHdlcOne) {
  const std::string s = "123456789";
  EXPECT_EQ(ros2::crc32(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0xCBF43926u);
  // Incremental equals whole.
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  EXPECT_EQ(ros2::crc32(p + 4, 5, ros2::crc32(p, 4)), 0xCBF43926u);
}

TEST(Mcap, EmptyFileHasMagicHeaderSummaryAndFooter) {
  const std::string path = ::testing::TempDir() + "fjr_empty.mcap";
  {
    ros2::McapWriter w(path, "ros2", "fjr");
    w.close();
  }
  std::ifstream f(path, std::ios::binary);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(f)), {});
  ASSERT_GE(b.size(), 16u + 29u);
  const unsigned char magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  EXPECT_TRUE(std::equal(magic, magic + 8, b.begin()));
  EXPECT_TRUE(std::equal(magic, magic + 8, b.end() - 8));
  EXPECT_EQ(b[8], 0x01);                  // Header
  EXPECT_EQ(b[b.size() - 8 - 29], 0x02);  // Footer: opcode, length 20, 8 + 8 + 4
  EXPECT_EQ(b[b.size() - 8 - 28], 20);
  // The Footer's CRC covers the summary through its summary_offset_start.
  auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
    return v;
  };
  const std::size_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_start = u64(footer + 9);
  ASSERT_GT(summary_start, 0u);
  std::uint32_t crc = 0;
  for (int i = 3; i >= 0; --i) crc = (crc << 8) | b[footer + 25 + static_cast<std::size_t>(i)];
  EXPECT_EQ(ros2::crc32(b.data() + summary_start, footer + 25 - summary_start), crc);
  std::remove(path.c_str());
}
