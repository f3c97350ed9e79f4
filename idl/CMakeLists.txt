# The wire contracts: IDL -> C++ by fastddsgen at build time, into the build tree.
# Plain CDR (@final types), no type objects (no -typeobject), so other vendors can read it.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

# fjr_idl_library(TARGET NAME SUBDIR WHAT): NAME.idl of this folder generated into
# build/idl/SUBDIR as the static library TARGET. fastddsgen's -d fails if the directory does
# not exist; -replace so stale files never survive. Generated code: no warning flags; the
# include dir is SYSTEM so it does not trip users' -W.
function(fjr_idl_library target name subdir what)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${subdir})
  set(generated ${out}/${name}.h ${out}/${name}.cxx ${out}/${name}PubSubTypes.h
                ${out}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${generated}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${out} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen: generating ${what}"
    VERBATIM)
  add_library(${target} STATIC ${generated})
  target_include_directories(${target} SYSTEM PUBLIC ${out})
  target_link_libraries(${target} PUBLIC fastcdr fastrtps)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

fjr_idl_library(fjr_idl fjr gen "the fjr wire types")
# The standard ROS 2 messages fjr publishes and records (ros2_msgs.idl, docs/ros2.md): their own
# library, so that fjr's wire types and ROS 2's never mix.
fjr_idl_library(fjr_ros2_idl ros2_msgs gen_ros2 "the ROS 2 message types")
