# DDS runtime of fjr: participant/QoS set-up, wire conversions, lock-step lane protocol,
# node programs and the launcher. Everything here links Fast DDS; the role libraries do not.
set(FJR_COSIM_SRC
    ${CMAKE_CURRENT_SOURCE_DIR}/dds.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/wire_convert.cpp)
foreach(extra lane.cpp launcher.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${extra})
    list(APPEND FJR_COSIM_SRC ${CMAKE_CURRENT_SOURCE_DIR}/${extra})
  endif()
endforeach()
add_library(fjr_cosim STATIC ${FJR_COSIM_SRC})
target_include_directories(fjr_cosim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_cosim PUBLIC fjr_idl fjr_runtime fastrtps fastcdr)
fjr_target_warnings(fjr_cosim)
