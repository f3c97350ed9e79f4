# DDS tests. Each integration test runs its nodes over loopback on its own domain id
# (FJR_TEST_DOMAIN_BASE + n) and is bounded by a ctest TIMEOUT.
include(GoogleTest)

add_executable(test_idl_roundtrip test_idl_roundtrip.cpp)
target_link_libraries(test_idl_roundtrip PRIVATE fjr_cosim GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_idl_roundtrip)
add_test(NAME dds.idl_roundtrip COMMAND test_idl_roundtrip)
set_tests_properties(dds.idl_roundtrip PROPERTIES TIMEOUT 60 LABELS dds)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/reliability_tests.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/optimize_tests.cmake AND TARGET fjr)
  include(${CMAKE_CURRENT_SOURCE_DIR}/optimize_tests.cmake)
endif()
