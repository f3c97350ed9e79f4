# DDS tests. Each integration test runs its nodes over loopback on its own domain id
# (FJR_TEST_DOMAIN_BASE + n) and is bounded by a ctest TIMEOUT.
include(GoogleTest)

# Registers every "Suite.Case;timeout" entry of the list named CASES_VAR as its own ctest test NAME_PREFIX.<case>
# running EXE --gtest_filter=<case>, with LABELS; cases matching KILL_REGEX (tests that kill
# processes) run in their own mount namespace with a private /dev/shm (private_shm.sh).
function(fjr_add_gtest_cases exe name_prefix labels kill_regex cases_var)
  foreach(entry ${${cases_var}})
    list(GET entry 0 case)
    list(GET entry 1 timeout)
    string(REPLACE "/" "." tname "${case}")
    if(NOT kill_regex STREQUAL "" AND case MATCHES "${kill_regex}")
      add_test(NAME ${name_prefix}.${tname} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/private_shm.sh
               $<TARGET_FILE:${exe}> --gtest_filter=${case})
    else()
      add_test(NAME ${name_prefix}.${tname} COMMAND ${exe} --gtest_filter=${case})
    endif()
    set_tests_properties(${name_prefix}.${tname} PROPERTIES TIMEOUT ${timeout} LABELS "${labels}")
  endforeach()
endfunction()

add_executable(test_idl_roundtrip test_idl_roundtrip.cpp)
target_link_libraries(test_idl_roundtrip PRIVATE fjr_cosim GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_idl_roundtrip)
add_test(NAME dds.idl_roundtrip COMMAND test_idl_roundtrip)
set_tests_properties(dds.idl_roundtrip PROPERTIES TIMEOUT 60 LABELS dds)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/reliability_tests.cmake)
if(TARGET fjr)
  include(${CMAKE_CURRENT_SOURCE_DIR}/security_tests.cmake)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/realtime_tests.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/optimize_tests.cmake AND TARGET fjr)
  include(${CMAKE_CURRENT_SOURCE_DIR}/optimize_tests.cmake)
endif()

# The DDS-free pieces of the lane protocol (labelled unit: no participant is created).
add_executable(test_lane_logic test_lane_logic.cpp)
target_link_libraries(test_lane_logic PRIVATE fjr_lane_logic GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_lane_logic)
gtest_discover_tests(test_lane_logic DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS unit)
