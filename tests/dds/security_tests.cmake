# DDS-Security (tests/dds/test_security.cpp): each case its own ctest test, DDS domain 200 + n,
# with a TIMEOUT. Secured runs go through the real node programs; the bad-file cases spawn
# fjr-plant and fjr; the optimisation spawns `fjr optimize`.
find_package(OpenSSL REQUIRED)
add_executable(test_security test_security.cpp)
target_link_libraries(test_security PRIVATE fjr_launch fjr_security_init GTest::gtest GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(test_security PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                           FJR_BINARY="$<TARGET_FILE:fjr>" FJR_PLANT="$<TARGET_FILE:fjr-plant>")
add_dependencies(test_security fjr fjr-optimizer fjr-plant fjr-reference fjr-controller fjr-forger)
# Every case its own ctest test by gtest discovery (the longest, the secured optimisation with
# two fake lanes, took 33-37 s on a 2-core machine; the 600 s timeout leaves room).
fjr_dds_test(test_security dds "dds;integration;security" 600)
