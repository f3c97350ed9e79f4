# `fjr optimize` over DDS (tests/dds/test_optimize.cpp): each case its own ctest test, DDS domain
# 180 + n, with a TIMEOUT. They spawn the fjr binary, which starts the lanes and fjr-optimizer.
add_executable(test_optimize test_optimize.cpp)
target_link_libraries(test_optimize PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_optimize PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                           FJR_BINARY="$<TARGET_FILE:fjr>")
add_dependencies(test_optimize fjr fjr-optimizer fjr-plant fjr-reference fjr-controller)
fjr_target_warnings(test_optimize)

set(FJR_OPTIMIZE_CASES
  "Optimize.R10OneLaneEqualsInProcessAndFindsTheOptimum\;240"
  "Optimize.KillingOneOfTwoLanesGivesTheSameAnswer\;240"
  "Optimize.InterruptedAndResumedEndsWithTheSameGains\;300"
  "Optimize.R01TwoLanesEqualsInProcessAndFindsTheOptimum\;180"
  "Optimize.NoLaneLeftIsAClearError\;120"
  "Optimize.KillingTheOptimizerFailsNamingItAndLeavesNothing\;120")
fjr_add_gtest_cases(test_optimize dds "dds;integration;optimize" "Kill|NoLaneLeft" FJR_OPTIMIZE_CASES)
