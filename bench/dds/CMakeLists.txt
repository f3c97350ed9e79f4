# bench_dds_loop: raw ping-pong vs the lock-step step time (B = 1, 9, 64), in one run.
add_executable(bench_dds_loop bench_dds_loop.cpp pingpong.cpp)
target_include_directories(bench_dds_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bench_dds_loop PRIVATE fjr_launch)
if(EXISTS ${FJR_SOURCE_ROOT}/launch/launcher.cpp)
  target_compile_definitions(bench_dds_loop PRIVATE FJR_BENCH_HAS_LAUNCHER=1)
  add_dependencies(bench_dds_loop fjr-plant fjr-reference fjr-controller)
else()
  target_compile_definitions(bench_dds_loop PRIVATE FJR_BENCH_HAS_LAUNCHER=0)
endif()
fjr_target_warnings(bench_dds_loop)

# bench_network: step time with the plant over a veth into a network namespace vs loopback
# (B = 1, 9) and with 5 % loss; needs root (skips otherwise).
if(TARGET fjr)
  add_executable(bench_network bench_network.cpp)
  target_link_libraries(bench_network PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_network PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                             FJR_BINARY_ROOT="${CMAKE_BINARY_DIR}")
  add_dependencies(bench_network fjr fjr-plant fjr-reference fjr-controller)
  fjr_target_warnings(bench_network)
endif()
