# DDS runtime of fjr: participant/QoS set-up, wire conversions, lock-step lane protocol,
# node programs and the launcher. Everything here links Fast DDS; the role libraries do not.
# The DDS-free pieces of the lane protocol (unit-tested on their own).
add_library(fjr_lane_logic STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/reference_window.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trace_chunker.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/realtime_plant.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/malformed_log.cpp

  ${CMAKE_CURRENT_SOURCE_DIR}/lane_identity.cpp)
target_include_directories(fjr_lane_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(fjr_lane_logic PUBLIC fjr_core fjr_controller Threads::Threads)
fjr_target_warnings(fjr_lane_logic)

add_library(fjr_cosim STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/dds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/network.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/profile_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/wire_convert.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/wire_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plant_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/reference_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/controller_node.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_client.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_watch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/children.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/shm_cleanup.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/distributed_evaluator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/optimize_launcher.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/security.cpp)
target_include_directories(fjr_cosim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(OpenSSL REQUIRED)
target_link_libraries(fjr_cosim PUBLIC fjr_lane_logic fjr_idl fjr_runtime fjr_optimizer fastrtps
                      fastcdr OpenSSL::Crypto)
# The node programs sit next to `fjr` (apps/), so the launcher finds them beside
# /proc/self/exe; FJR_NODE_BUILD_DIR is the fallback for tests and benches elsewhere.
set(FJR_NODE_DIR ${CMAKE_BINARY_DIR}/apps)
target_compile_definitions(fjr_cosim PRIVATE FJR_NODE_BUILD_DIR="${FJR_NODE_DIR}")
fjr_target_warnings(fjr_cosim)

foreach(role plant reference controller)
  add_executable(fjr-${role} ${CMAKE_CURRENT_SOURCE_DIR}/nodes/${role}_main.cpp)
  target_link_libraries(fjr-${role} PRIVATE fjr_cosim)
  set_target_properties(fjr-${role} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
  fjr_target_warnings(fjr-${role})
  install(TARGETS fjr-${role} RUNTIME DESTINATION bin)
endforeach()

# The optimiser node (`fjr optimize` starts it with the lanes).
add_executable(fjr-optimizer ${CMAKE_CURRENT_SOURCE_DIR}/nodes/optimizer_main.cpp)
target_link_libraries(fjr-optimizer PRIVATE fjr_cosim fjr_optimizer)
set_target_properties(fjr-optimizer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
fjr_target_warnings(fjr-optimizer)
install(TARGETS fjr-optimizer RUNTIME DESTINATION bin)
# What a participant without DDS-Security sees of a domain (the rogue of docker/secure.yaml).
add_executable(fjr-listen ${CMAKE_CURRENT_SOURCE_DIR}/nodes/listen_main.cpp)
target_link_libraries(fjr-listen PRIVATE fjr_cosim)
set_target_properties(fjr-listen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${FJR_NODE_DIR})
fjr_target_warnings(fjr-listen)
install(TARGETS fjr-listen RUNTIME DESTINATION bin)
add_custom_target(fjr_nodes DEPENDS fjr-plant fjr-reference fjr-controller fjr-optimizer)
