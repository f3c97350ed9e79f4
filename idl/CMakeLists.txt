# The wire contract: fjr.idl -> C++ by fastddsgen at build time, into the build tree.
# Plain CDR (@final types), no type objects (no -typeobject), so other vendors can read it.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(FJR_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/fjr.idl)
set(FJR_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(FJR_IDL_GENERATED
    ${FJR_IDL_OUT}/fjr.h ${FJR_IDL_OUT}/fjr.cxx
    ${FJR_IDL_OUT}/fjrPubSubTypes.h ${FJR_IDL_OUT}/fjrPubSubTypes.cxx)

# fastddsgen's -d fails if the directory does not exist; -replace so stale files never survive.
add_custom_command(
  OUTPUT ${FJR_IDL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FJR_IDL_OUT}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${FJR_IDL_OUT} ${FJR_IDL_FILE}
  DEPENDS ${FJR_IDL_FILE}
  COMMENT "fastddsgen: generating the fjr wire types"
  VERBATIM)

add_library(fjr_idl STATIC ${FJR_IDL_GENERATED})
# Generated code: no warning flags; the include dir is SYSTEM so it does not trip users' -W.
target_include_directories(fjr_idl SYSTEM PUBLIC ${FJR_IDL_OUT})
target_link_libraries(fjr_idl PUBLIC fastcdr fastrtps)
set_target_properties(fjr_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The standard ROS 2 messages fjr publishes and records (ros2_msgs.idl, docs/ros2.md): their own
# library, so that fjr's wire types and ROS 2's never mix.
set(FJR_ROS2_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msgs.idl)
set(FJR_ROS2_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen_ros2)
set(FJR_ROS2_IDL_GENERATED
    ${FJR_ROS2_IDL_OUT}/ros2_msgs.h ${FJR_ROS2_IDL_OUT}/ros2_msgs.cxx
    ${FJR_ROS2_IDL_OUT}/ros2_msgsPubSubTypes.h ${FJR_ROS2_IDL_OUT}/ros2_msgsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${FJR_ROS2_IDL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FJR_ROS2_IDL_OUT}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${FJR_ROS2_IDL_OUT} ${FJR_ROS2_IDL_FILE}
  DEPENDS ${FJR_ROS2_IDL_FILE}
  COMMENT "fastddsgen: generating the ROS 2 message types"
  VERBATIM)
add_library(fjr_ros2_idl STATIC ${FJR_ROS2_IDL_GENERATED})
target_include_directories(fjr_ros2_idl SYSTEM PUBLIC ${FJR_ROS2_IDL_OUT})
target_link_libraries(fjr_ros2_idl PUBLIC fastcdr fastrtps)
set_target_properties(fjr_ros2_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
