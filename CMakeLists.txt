cmake_minimum_required(VERSION 3.25)
project(fjr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# One set of floating-point flags for every target: bit-identical results across processes
# depend on it (docs/architecture.md, "Determinism"). No -ffast-math, no -march=native.
set(FJR_FP_FLAGS -ffp-contract=off -fno-fast-math)
set(FJR_WARN_FLAGS -Wall -Wextra -Wpedantic)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug
# 105329, a false positive); it is not a warning about this project's code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND FJR_WARN_FLAGS -Wno-restrict)
endif()
add_compile_options(${FJR_FP_FLAGS})

# ccache, when installed, makes rebuilds (and builds in several work trees) cheap.
find_program(FJR_CCACHE ccache)
if(FJR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FJR_CCACHE})
endif()

option(FJR_WITH_DDS "Build the Fast DDS nodes, launcher and tests" ON)
option(FJR_WERROR "Treat the project's warnings as errors (CI)" OFF)
# -DFJR_SANITIZE=address,undefined (or thread): every target, the project's and the generated
# code, built and linked with -fsanitize=<list>; UBSan stops at the first report.
set(FJR_SANITIZE "" CACHE STRING "Sanitizers for -fsanitize= (e.g. address,undefined or thread)")
if(FJR_SANITIZE)
  add_compile_options(-fsanitize=${FJR_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${FJR_SANITIZE})
  if(FJR_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
if(FJR_WERROR)
  list(APPEND FJR_WARN_FLAGS -Werror)
endif()
option(FJR_BUILD_TESTS "Build the tests" ON)
option(FJR_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 QUIET)

# Helper: every project target gets the warnings (generated code does not).
function(fjr_target_warnings tgt)
  target_compile_options(${tgt} PRIVATE ${FJR_WARN_FLAGS})
endfunction()

set(FJR_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
configure_file(core/fjr/core/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/fjr/core/version.hpp @ONLY)

add_subdirectory(core)
add_subdirectory(reference)
add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(config)
add_subdirectory(runtime)
add_subdirectory(optimizer)
add_subdirectory(fmi)
if(FJR_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  # The node programs (lane/, launch/) sit next to `fjr` (apps/).
  set(FJR_NODE_DIR ${CMAKE_BINARY_DIR}/apps)
  add_subdirectory(idl)
  add_subdirectory(wire)
  add_subdirectory(dds)
  add_subdirectory(ros2)
  add_subdirectory(lane)
  add_subdirectory(launch)
endif()
add_subdirectory(apps)

if(FJR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FJR_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Install layout (`cmake --install build --prefix P`): P/bin/ holds fjr and the node programs
# (the launcher finds the nodes beside its own executable), P/share/fjr/ the plot script
# (found as ../share/fjr/plot_run.py from bin/), the scenarios and the Fast DDS profiles, laid
# out as in the source tree so a scenario's relative `dds.profile` still resolves.
install(DIRECTORY scenarios/ DESTINATION share/fjr/scenarios FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY profiles/ DESTINATION share/fjr/profiles FILES_MATCHING PATTERN "*.xml")
