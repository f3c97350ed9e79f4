# The ROS 2 wire convention (names, types, QoS, domain), the mirror of a lock-step run and the
# MCAP recording (docs/ros2.md). Links dds/ and core/, nothing above them.
add_library(fjr_ros2 STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/ros2.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mirror.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mcap.cpp)
target_include_directories(fjr_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_ros2 PUBLIC fjr_dds fjr_ros2_idl fjr_core)
fjr_target_warnings(fjr_ros2)
