# The wire: conversion between the core structs and the IDL types, the rules a decoded sample
# must keep, the topic names and lane identity (GUID prefixes). Creates no participant.
add_library(fjr_wire STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/wire_convert.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/wire_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lane_identity.cpp)
target_include_directories(fjr_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_wire PUBLIC fjr_idl fjr_core)
fjr_target_warnings(fjr_wire)
