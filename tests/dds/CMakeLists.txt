# DDS tests. Each integration case runs its nodes over loopback on its own domain id (set in its
# source: test_distributed 150.., test_reliability 120.., test_garbage 145, test_optimize 180..)
# and is bounded by a ctest TIMEOUT. gtest's test discovery makes every case its own ctest test,
# so a new TEST is never forgotten. Every case runs through private_shm.sh (the executable's
# CROSSCOMPILING_EMULATOR): in its own mount namespace with a private /dev/shm, so that the
# files killed nodes leave never reach other tests running at the same time.
include(GoogleTest)

# fjr_dds_test(EXE SOURCE LABELS TIMEOUT [SANITIZE FILTER]): the executable, and its cases
# discovered as ctest tests <prefix>.<Suite.Case>; the cases matching the gtest filter SANITIZE
# (hostile traffic, killed nodes) get the label `sanitize` (the sanitizer build of CI).
function(fjr_dds_test exe prefix labels timeout)
  cmake_parse_arguments(ARG "" "SANITIZE" "" ${ARGN})
  set_target_properties(${exe} PROPERTIES CROSSCOMPILING_EMULATOR
                                          ${CMAKE_CURRENT_SOURCE_DIR}/private_shm.sh)
  fjr_target_warnings(${exe})
  # One label per case: CMake 3.25's gtest_discover_tests flattens PROPERTIES, so a list value
  # keeps only its first element (the rest became bogus property names, and `ctest -L sanitize`
  # found nothing). The cases of the SANITIZE filter are labelled `sanitize`, the others by
  # the first of `labels`.
  list(GET labels 0 labels_one)
  set(labels_san sanitize)
  if(ARG_SANITIZE)
    gtest_discover_tests(${exe} TEST_PREFIX ${prefix}. TEST_FILTER ${ARG_SANITIZE}
                         DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                         PROPERTIES TIMEOUT ${timeout} LABELS "${labels_san}")
    if(NOT ARG_SANITIZE STREQUAL "*")
      gtest_discover_tests(${exe} TEST_PREFIX ${prefix}. TEST_FILTER -${ARG_SANITIZE}
                           DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT ${timeout} LABELS "${labels_one}")
    endif()
  else()
    gtest_discover_tests(${exe} TEST_PREFIX ${prefix}. DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                         PROPERTIES TIMEOUT ${timeout} LABELS "${labels_one}")
  endif()
endfunction()

add_executable(test_idl_roundtrip test_idl_roundtrip.cpp)
target_link_libraries(test_idl_roundtrip PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
fjr_dds_test(test_idl_roundtrip dds.idl "dds" 60)

# Lock-step runs against the in-process bits, holds, transports, lanes, network safety.
add_executable(test_distributed test_distributed.cpp)
target_link_libraries(test_distributed PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_compile_definitions(test_distributed PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_distributed fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_distributed dds "dds;integration" 240 SANITIZE "*Killing*")

# plant: {fmu: ...}: the exported plant FMU hosted by fjr-plant, against the built-in plant.
add_executable(test_fmu_plant_dds test_fmu_plant.cpp)
target_link_libraries(test_fmu_plant_dds PRIVATE fjr_launch fjr_fmi GTest::gtest GTest::gtest_main)
target_include_directories(test_fmu_plant_dds PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
target_compile_definitions(test_fmu_plant_dds PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                                                      FJR_FMU_LIBRARY="$<TARGET_FILE:fjr_fmu>")
add_dependencies(test_fmu_plant_dds fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_fmu_plant_dds dds.fmu "dds;integration" 240)

# Reliability under faults: packet loss, hostile messages, diverging members, /dev/shm
# leftovers, killed nodes, soak.
add_executable(test_reliability test_reliability.cpp)
target_link_libraries(test_reliability PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_compile_definitions(test_reliability PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_reliability fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_reliability reliability "dds;integration;reliability" 300
             SANITIZE "Hostile.*:Crash/*")

# Memory safety: 500 episodes under garbage traffic on every topic.
add_executable(test_garbage test_garbage.cpp)
target_link_libraries(test_garbage PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_compile_definitions(test_garbage PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_garbage fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_garbage garbage "dds;integration;reliability" 600 SANITIZE "*")

# `fjr optimize` over DDS: the cases spawn the fjr binary, which starts the lanes and
# fjr-optimizer.
if(TARGET fjr)
  add_executable(test_optimize test_optimize.cpp)
  target_link_libraries(test_optimize PRIVATE GTest::gtest GTest::gtest_main
                                              nlohmann_json::nlohmann_json)
  target_compile_definitions(test_optimize PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                                                   FJR_BINARY="$<TARGET_FILE:fjr>")
  add_dependencies(test_optimize fjr fjr-optimizer fjr-plant fjr-reference fjr-controller
                   fjr-forger)
  fjr_dds_test(test_optimize dds "dds;integration;optimize" 300)
  # How `fjr optimize` judges its children's exits (exit codes, not files), with node programs
  # that are shell scripts; domain 232.
  add_executable(test_optimize_exits test_optimize_exits.cpp)
  target_link_libraries(test_optimize_exits PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_optimize_exits PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
  fjr_dds_test(test_optimize_exits dds "dds" 120)
  include(${CMAKE_CURRENT_SOURCE_DIR}/security_tests.cmake)
  # fjr-listen (the rogue of docker/secure.yaml) sees an unsecured lane, and nothing of a
  # secured one; domain 196.
  add_test(NAME dds.Listen.SeesAnUnsecuredLaneAndNothingOfASecuredOne
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/private_shm.sh
                   ${CMAKE_CURRENT_SOURCE_DIR}/listen_test.sh $<TARGET_FILE:fjr>
                   $<TARGET_FILE:fjr-listen> ${FJR_SOURCE_ROOT}/scenarios/paper_r10.yaml 196)
  set_tests_properties(dds.Listen.SeesAnUnsecuredLaneAndNothingOfASecuredOne
                       PROPERTIES TIMEOUT 150 LABELS dds)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/realtime_tests.cmake)

# The DDS-free pieces of the lane protocol (labelled unit: no participant is created).
add_executable(test_lane_logic test_lane_logic.cpp test_malformed_log.cpp test_claim_machine.cpp)
target_link_libraries(test_lane_logic PRIVATE fjr_lane_logic fjr_wire fjr_dds fjr_runtime GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_lane_logic)
gtest_discover_tests(test_lane_logic DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS unit)
# The launchers' DDS-free decisions (no participant is created).
add_executable(test_launch_logic test_launch_logic.cpp)
target_link_libraries(test_launch_logic PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_launch_logic)
gtest_discover_tests(test_launch_logic DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS unit)

# The trust boundary (lane ownership, pinned peers) against a hostile participant.
add_executable(fjr-forger fjr_forger.cpp)
target_link_libraries(fjr-forger PRIVATE fjr_launch)
set_target_properties(fjr-forger PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
fjr_target_warnings(fjr-forger)
# The stranger of the hostile-bytes tests: raw malformed samples under every fjr type name.
add_executable(fjr-raw-flood fjr_raw_flood.cpp)
target_link_libraries(fjr-raw-flood PRIVATE fjr_launch)
target_include_directories(fjr-raw-flood PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
set_target_properties(fjr-raw-flood PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
fjr_target_warnings(fjr-raw-flood)
add_executable(test_trust test_trust.cpp)
target_link_libraries(test_trust PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_include_directories(test_trust PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
target_compile_definitions(test_trust PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_trust fjr-plant fjr-reference fjr-controller fjr-forger)
fjr_dds_test(test_trust dds "dds;integration" 120 SANITIZE "Trust.Forged*")
# Lanes across hosts made of network namespaces (issue 10): network QoS and XML, remote plant
# over a veth with multicast, unicast peers, a Discovery Server, loss, kills, two-host optimize.
if(TARGET fjr)
  add_executable(test_network test_network.cpp)
  target_link_libraries(test_network PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_network PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                             FJR_BINARY_ROOT="${CMAKE_BINARY_DIR}"
                             FJR_FRICTION_FMU_DIR="${FJR_FRICTION_FMU_DIR}")
  add_dependencies(test_network fjr fjr-plant fjr-reference fjr-controller fjr-optimizer
                   friction_fmus)
  fjr_dds_test(test_network network "dds;integration;network" 300)
endif()
# Hostile bytes (issue 21): raw malformed samples under every fjr type name on every topic, during
# `fjr run`, `fjr optimize`, a secured run (plant certificate) and fjr-listen; domains 165..168.
add_executable(test_hostile_bytes test_hostile_bytes.cpp)
target_link_libraries(test_hostile_bytes PRIVATE fjr_launch fjr_security_init GTest::gtest GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_include_directories(test_hostile_bytes PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
target_compile_definitions(test_hostile_bytes PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
# Only what the sanitize-labelled cases need (CI's ASan stage builds this target alone); the
# optimisation and listener cases use fjr, fjr-optimizer and fjr-listen of the full build.
add_dependencies(test_hostile_bytes fjr-plant fjr-reference fjr-controller fjr-raw-flood)
# The secured case is not in the sanitizer stage: under ASan it takes about 60 s of both cores
# (DDS-Security and the flood), and beside it the 500-episode garbage test lost its nodes'
# liveliness (1 s lease) once; it runs in the normal build.
fjr_dds_test(test_hostile_bytes dds "dds;integration" 600
             SANITIZE "HostileBytes.Every*:HostileBytes.RawSamplesOnEvery*")

# Foreign text (a forged LaneStatus host, an Ack(BUSY) detail) never breaks summary.json:
# `fjr run` on domain 221 against a foreign participant.
if(TARGET fjr)
  add_executable(test_foreign_text test_foreign_text.cpp)
  target_link_libraries(test_foreign_text PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_foreign_text PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                                                       FJR_BINARY="$<TARGET_FILE:fjr>")
  add_dependencies(test_foreign_text fjr fjr-plant fjr-reference fjr-controller)
  fjr_dds_test(test_foreign_text dds "dds;integration" 300)
endif()

# The modelled effects over DDS, and `fjr sweep` over two lanes (domains 255-259).
add_executable(test_studies test_studies.cpp)
target_link_libraries(test_studies PRIVATE fjr_launch GTest::gtest GTest::gtest_main)
target_compile_definitions(test_studies PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
add_dependencies(test_studies fjr-plant fjr-reference fjr-controller)
fjr_dds_test(test_studies dds "dds;integration" 300)
