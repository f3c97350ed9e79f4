#pragma once
// The ROS 2 namespace rule, in core so that the scenario parser (config/) and the ROS 2 module
// (ros2/) check the same one.
#include <string>

namespace fjr::ros2 {

// Why `ns` is not a ROS 2 namespace ("" when it is): "/" or "/a/b" with tokens of letters,
// digits and '_' that do not start with a digit, no "//", no trailing '/'.
std::string namespace_problem(const std::string& ns);

}  // namespace fjr::ros2
