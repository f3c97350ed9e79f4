# Integration tests: every gtest case is its own ctest test (own domain id, own TIMEOUT).
add_executable(test_distributed test_distributed.cpp)
target_link_libraries(test_distributed PRIVATE fjr_cosim GTest::gtest GTest::gtest_main)
target_compile_definitions(test_distributed PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_distributed fjr-plant fjr-reference fjr-controller)
fjr_target_warnings(test_distributed)

set(FJR_DDS_CASES
  "Holds/BitIdentical.DistributedEqualsInProcess/zoh_1ms\;120"
  "Holds/BitIdentical.DistributedEqualsInProcess/affine_1ms\;120"
  "Holds/BitIdentical.DistributedEqualsInProcess/zoh_10ms\;120"
  "Holds/BitIdentical.DistributedEqualsInProcess/affine_10ms\;120"
  "Distributed.MotorNoiseBitIdenticalAndBounded\;120"
  "Distributed.EnsembleOf9EqualsNineSingleRuns\;240"
  "Distributed.TwoLanesOnOneDomainConcurrently\;120"
  "Distributed.UdpOnlyWithoutDataSharingSameBits\;120"
  "Distributed.ShmOnlySameBits\;120"
  "Distributed.BadProfileIsInputError\;60"
  "Distributed.KillingThePlantFailsFastNamingIt\;90"
  "Distributed.NoTrafficLeavesLoopback\;120")
fjr_add_gtest_cases(test_distributed dds "dds;integration" "Killing" FJR_DDS_CASES)
