# The lane: the lock-step protocol between the plant, reference and controller nodes and the
# client that drives them (claim, episode, trace, liveness), and the node programs.
# The DDS-free pieces of the protocol (unit-tested on their own).
find_package(Threads REQUIRED)
add_library(fjr_lane_logic STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/reference_window.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trace_chunker.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/realtime_plant.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/claim_machine.cpp)
target_include_directories(fjr_lane_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_lane_logic PUBLIC fjr_core fjr_controller Threads::Threads)
fjr_target_warnings(fjr_lane_logic)

add_library(fjr_lane STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plant_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reference_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/controller_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_client.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_watch.cpp
  # ROS 2 robots (docs/ros2.md): fjr's controller against one, fjr's plant as one
  ${CMAKE_CURRENT_SOURCE_DIR}/ros2_robot.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ros2_plant.cpp)
target_include_directories(fjr_lane PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_lane PUBLIC fjr_lane_logic fjr_dds fjr_wire fjr_runtime fjr_ros2 fjr_fmi)
fjr_target_warnings(fjr_lane)

# The node programs sit next to `fjr` (apps/), so the launcher finds them beside
# /proc/self/exe; FJR_NODE_BUILD_DIR (launch/) is the fallback for tests and benches elsewhere.
# FJR_NODE_DIR (the top CMakeLists.txt): where the node programs are built.
foreach(role plant reference controller)
  add_executable(fjr-${role} ${CMAKE_CURRENT_SOURCE_DIR}/nodes/${role}_main.cpp)
  target_link_libraries(fjr-${role} PRIVATE fjr_lane)
  set_target_properties(fjr-${role} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
  fjr_target_warnings(fjr-${role})
  install(TARGETS fjr-${role} RUNTIME DESTINATION bin)
endforeach()
# What a participant without DDS-Security sees of a domain (the rogue of docker/secure.yaml).
add_executable(fjr-listen ${CMAKE_CURRENT_SOURCE_DIR}/nodes/listen_main.cpp)
target_link_libraries(fjr-listen PRIVATE fjr_lane)
set_target_properties(fjr-listen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
fjr_target_warnings(fjr-listen)
install(TARGETS fjr-listen RUNTIME DESTINATION bin)
