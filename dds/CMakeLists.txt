# DDS plumbing: participants, typed readers and writers behind the decode guard, QoS, the
# network options as participant QoS, shared-memory leftovers, DDS-Security checks and
# properties (the keys are made beside their command: apps/security_init.cpp), the Discovery
# Server command.
add_library(fjr_dds STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/dds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/network.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/profile_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/shm_cleanup.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/malformed_log.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/security.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ssl.cpp)
target_include_directories(fjr_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(OpenSSL REQUIRED)
target_link_libraries(fjr_dds PUBLIC fjr_wire fjr_core fastrtps fastcdr OpenSSL::Crypto)
fjr_target_warnings(fjr_dds)
