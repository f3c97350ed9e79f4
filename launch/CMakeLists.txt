# Launching: child processes, the run and optimise launchers, the distributed evaluator (the
# optimiser's view of N lanes) and the optimiser node.
add_library(fjr_launch STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/children.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/optimize_launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_exits.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_launch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sweep_launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/distributed_evaluator.cpp)
target_include_directories(fjr_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_launch PUBLIC fjr_lane fjr_dds fjr_ros2 fjr_runtime fjr_optimizer)
target_compile_definitions(fjr_launch PRIVATE FJR_NODE_BUILD_DIR="${FJR_NODE_DIR}")
fjr_target_warnings(fjr_launch)

# The optimiser node (`fjr optimize` starts it with the lanes).
add_executable(fjr-optimizer ${CMAKE_CURRENT_SOURCE_DIR}/nodes/optimizer_main.cpp)
target_link_libraries(fjr-optimizer PRIVATE fjr_launch fjr_optimizer)
set_target_properties(fjr-optimizer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
fjr_target_warnings(fjr-optimizer)
install(TARGETS fjr-optimizer RUNTIME DESTINATION bin)
add_custom_target(fjr_nodes DEPENDS fjr-plant fjr-reference fjr-controller fjr-optimizer)
