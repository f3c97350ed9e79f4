# Fuzzing the scenario parser (issue 5, "Bad input").
#
# FuzzScenarioParser: fuzz_scenario.cpp (LLVMFuzzerTestOneInput) driven by fuzz_driver.cpp over
# a generated, deterministic corpus (scenarios/*.yaml, hand-written inputs and their mutations),
# bounded by 20000 inputs or 60 s. Needs no libFuzzer.
add_executable(fuzz_scenario_driver fuzz_driver.cpp fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario_driver PRIVATE fjr_config)
fjr_target_warnings(fuzz_scenario_driver)
add_test(NAME FuzzScenarioParser
         COMMAND fuzz_scenario_driver --seeds ${FJR_SOURCE_ROOT}/scenarios --iterations 20000
                 --seconds 60 --crash-file ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scenario_crash.yaml)
set_tests_properties(FuzzScenarioParser PROPERTIES TIMEOUT 180 LABELS fuzz)

# A real libFuzzer target (off by default): configure with clang, e.g.
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DFJR_WITH_DDS=OFF \
#         -DFJR_BUILD_BENCH=OFF -DFJR_FUZZ_LIBFUZZER=ON
#   cmake --build build-fuzz --target fuzz_scenario
#   build-fuzz/tests/fuzz/fuzz_scenario -max_total_time=300 CORPUS_DIR scenarios
# The sources of config/ are compiled into the target again with the fuzzer's coverage
# instrumentation (the copies in libfjr_config.a are then not linked), with ASan and UBSan.
option(FJR_FUZZ_LIBFUZZER "Build the libFuzzer target fuzz_scenario (needs clang)" OFF)
if(FJR_FUZZ_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FJR_FUZZ_LIBFUZZER needs clang (-DCMAKE_CXX_COMPILER=clang++), "
                        "not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(FJR_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g)
  set(FJR_CONFIG_SOURCES detail.cpp diff.cpp objective.cpp overrides.cpp parse.cpp resolved.cpp
                         validate.cpp)
  list(TRANSFORM FJR_CONFIG_SOURCES PREPEND ${FJR_SOURCE_ROOT}/config/)
  add_executable(fuzz_scenario fuzz_scenario.cpp ${FJR_CONFIG_SOURCES})
  target_compile_options(fuzz_scenario PRIVATE ${FJR_FUZZ_FLAGS})
  target_link_options(fuzz_scenario PRIVATE ${FJR_FUZZ_FLAGS})
  target_link_libraries(fuzz_scenario PRIVATE fjr_config yaml-cpp)
  fjr_target_warnings(fuzz_scenario)
  # A short bounded run in ctest; the corpus grows in the build directory.
  set(FJR_FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus)
  file(MAKE_DIRECTORY ${FJR_FUZZ_CORPUS})
  add_test(NAME FuzzScenarioLibFuzzer
           COMMAND fuzz_scenario -max_total_time=60 -seed=1 -max_len=8192 -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1 ${FJR_FUZZ_CORPUS}
                   ${FJR_SOURCE_ROOT}/scenarios)
  set_tests_properties(FuzzScenarioLibFuzzer PROPERTIES TIMEOUT 180 LABELS fuzz)
endif()

# FuzzWireDecode (issue 21, "Hostile bytes"): fuzz_wire.cpp, the decode path of every reader
# (GuardedType, sample_defect, from_wire) over arbitrary bytes under each of the nine wire
# types, seeded with a valid sample and the hostile payloads of each (tests/support/
# wire_samples.hpp), bounded by 1,000,000 inputs or 60 s.
# Labelled `sanitize` too: CI runs it in the ASan + UBSan build.
if(FJR_WITH_DDS)
  add_executable(fuzz_wire_driver fuzz_driver.cpp fuzz_wire.cpp)
  target_link_libraries(fuzz_wire_driver PRIVATE fjr_launch)
  target_include_directories(fuzz_wire_driver PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
  fjr_target_warnings(fuzz_wire_driver)
  add_test(NAME FuzzWireDecode
           COMMAND fuzz_wire_driver --iterations 1000000 --seconds 60
                   --crash-file ${CMAKE_CURRENT_BINARY_DIR}/fuzz_wire_crash.bin)
  set_tests_properties(FuzzWireDecode PROPERTIES TIMEOUT 180 LABELS sanitize)
endif()
