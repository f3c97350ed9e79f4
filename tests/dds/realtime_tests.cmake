# Real-time pacing over DDS (tests/dds/test_realtime.cpp): one ctest test per case.
add_executable(test_realtime test_realtime.cpp)
target_link_libraries(test_realtime PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_compile_definitions(test_realtime PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_realtime fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_realtime dds "dds;integration;realtime" 120)
