<?xml version="1.0"?>
<package format="3">
  <name>fjr_robot</name>
  <version>0.1.0</version>
  <description>The single-link flexible-joint robot of fjr: URDF, ros2_control controllers and a
    launch file (docs/ros2.md in the fjr repository; untested: no ROS 2 on Debian 12).</description>
  <maintainer email="fjr@localhost">fjr</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>controller_manager</exec_depend>
  <exec_depend>joint_state_broadcaster</exec_depend>
  <exec_depend>effort_controllers</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
