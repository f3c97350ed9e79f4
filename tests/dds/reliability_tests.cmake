# Reliability under faults (issue 5, tests/dds/test_reliability.cpp): packet loss, hostile
# messages, diverging members, /dev/shm leftovers, killed nodes, soak. Every gtest case is its
# own ctest test with its own DDS domain id (120..139, in the source) and a TIMEOUT.
add_executable(test_reliability test_reliability.cpp)
target_link_libraries(test_reliability PRIVATE fjr_cosim GTest::gtest GTest::gtest_main)
target_compile_definitions(test_reliability PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_reliability fjr-plant fjr-reference fjr-controller)
fjr_target_warnings(test_reliability)

set(FJR_RELIABILITY_CASES
  "Loss/PacketLoss.R10BitIdenticalToInProcess/p0\;120"
  "Loss/PacketLoss.R10BitIdenticalToInProcess/p10\;180"
  "Loss/PacketLoss.R10BitIdenticalToInProcess/p30\;240"
  "PacketLossOption.OutOfRangeIsInputError\;30"
  "Hostile.PlantNeverIntegratesNonFiniteInput\;30"
  "Hostile.ForeignAndMalformedSamplesAreRejectedAndCounted\;120"
  "Diverged.UnstableMemberEndsDivergedWithoutJ\;120"
  "Shm.HeldFilesAreKeptUnheldOldFilesRemoved\;30"
  "Shm.KilledPlantLeftoversAreRemovedByTheNextRun\;120"
  "Crash/KillNode.ReportedByNameFastAndNothingLeft/plant\;90"
  "Crash/KillNode.ReportedByNameFastAndNothingLeft/controller\;90"
  "Crash/KillNode.ReportedByNameFastAndNothingLeft/reference\;90"
  "Soak.FiveHundredEpisodesThroughOneSetOfNodes\;300")
fjr_add_gtest_cases(test_reliability reliability "dds;integration;reliability" "^Crash/" FJR_RELIABILITY_CASES)
