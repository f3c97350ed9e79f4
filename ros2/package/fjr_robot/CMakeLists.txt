# The ROS 2 package fjr_robot (colcon build in a ROS 2 workspace; not part of fjr's own build,
# which never enters this folder). Installs the URDF, the controllers and the launch file.
cmake_minimum_required(VERSION 3.16)
project(fjr_robot NONE)
find_package(ament_cmake REQUIRED)
install(DIRECTORY urdf config launch DESTINATION share/${PROJECT_NAME})
ament_package()
