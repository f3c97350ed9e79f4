include(GoogleTest)
# Every unit test file is its own executable over the pure-logic libraries.
set(FJR_UNIT_TESTS test_controller test_core test_effects test_ensemble test_episode_observer test_optimizer
                   test_output test_pacing test_paper test_plant test_reference test_scenario
                   test_text)
foreach(name ${FJR_UNIT_TESTS})
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE fjr_runtime fjr_optimizer GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
  fjr_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
endforeach()
# fmi/: the exported FMUs against the in-process loop (docs/fmi.md).
add_executable(test_fmi fmi/test_fmi.cpp)
target_link_libraries(test_fmi PRIVATE fjr_runtime fjr_fmi GTest::gtest GTest::gtest_main)
target_compile_definitions(test_fmi PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                                            FJR_FMU_LIBRARY="$<TARGET_FILE:fjr_fmu>")
fjr_target_warnings(test_fmi)
gtest_discover_tests(test_fmi DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
# plant: {fmu: ...}: the exported plant FMU as the plant of the in-process loop.
add_executable(test_fmu_plant fmi/test_fmu_plant.cpp)
target_link_libraries(test_fmu_plant PRIVATE fjr_runtime fjr_fmi fjr_config GTest::gtest
                                             GTest::gtest_main)
target_include_directories(test_fmu_plant PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(test_fmu_plant PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}"
                                                  FJR_FMU_LIBRARY="$<TARGET_FILE:fjr_fmu>")
fjr_target_warnings(test_fmu_plant)
gtest_discover_tests(test_fmu_plant DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
# A co-simulation FMU written by hand in C (fmi/friction_fmu): the robot with link friction and a
# motor dead zone, and its frictionless twin (same library, other resources/params.txt), zipped
# into build/tests/fmi/{friction,frictionless}_plant.fmu; the import path tested against an FMU
# fjr's exporter did not make (tests/cli/test_fmu_optimize.py).
enable_language(C)
add_library(friction_plant MODULE fmi/friction_fmu/friction_plant.c)
set_target_properties(friction_plant PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
target_compile_options(friction_plant PRIVATE -Wall -Wextra)
target_link_libraries(friction_plant PRIVATE m)
set(FJR_TEST_FMUS)
foreach(variant friction frictionless)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/fmi/${variant})
  if(variant STREQUAL "friction")
    set(FRICTION_B 0.05)
    set(FRICTION_D 0.02)
  else()
    set(FRICTION_B 0)
    set(FRICTION_D 0)
  endif()
  configure_file(fmi/friction_fmu/modelDescription.xml.in ${dir}/modelDescription.xml @ONLY)
  file(WRITE ${dir}/resources/params.txt "b ${FRICTION_B}\nD ${FRICTION_D}\n")
  set(fmu ${CMAKE_CURRENT_BINARY_DIR}/fmi/${variant}_plant.fmu)
  add_custom_command(
    OUTPUT ${fmu}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}/binaries/linux64
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:friction_plant>
            ${dir}/binaries/linux64/friction_plant.so
    COMMAND ${CMAKE_COMMAND} -E chdir ${dir} ${CMAKE_COMMAND} -E tar cf ${fmu} --format=zip
            modelDescription.xml binaries resources
    DEPENDS friction_plant ${dir}/modelDescription.xml ${dir}/resources/params.txt
    COMMENT "zipping the hand-written test FMU ${variant}_plant.fmu")
  list(APPEND FJR_TEST_FMUS ${fmu})
endforeach()
add_custom_target(friction_fmus ALL DEPENDS ${FJR_TEST_FMUS})
set(FJR_FRICTION_FMU_DIR ${CMAKE_CURRENT_BINARY_DIR}/fmi)
if(FJR_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(FJR_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/interop/CMakeLists.txt)
  add_subdirectory(interop)
endif()
if(FJR_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ros2/CMakeLists.txt)
  add_subdirectory(ros2)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
# The install layout (bin/, share/fjr/) that the launcher and docker/Dockerfile rely on.
add_test(NAME InstallPutsProgramsInBinAndDataInShareFjr
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-layout-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install_layout.cmake)
set_tests_properties(InstallPutsProgramsInBinAndDataInShareFjr PROPERTIES TIMEOUT 120 LABELS unit)
# The compose files of docker/ are valid (docker-compose validates offline; no engine needed).
find_program(FJR_DOCKER_COMPOSE docker-compose)
if(FJR_DOCKER_COMPOSE)
  file(GLOB FJR_COMPOSE_FILES CONFIGURE_DEPENDS ${FJR_SOURCE_ROOT}/docker/*.yaml)
  foreach(f ${FJR_COMPOSE_FILES})
    get_filename_component(demo ${f} NAME_WE)
    add_test(NAME DockerComposeFileIsValid.${demo} COMMAND ${FJR_DOCKER_COMPOSE} -f ${f} config -q)
    set_tests_properties(DockerComposeFileIsValid.${demo} PROPERTIES TIMEOUT 60)
  endforeach()
endif()

# No test file is forgotten: every tests/**/test_*.cpp is a source of a target defined under
# tests/, and every tests/**/test_*.py and test_*.sh is named by a CMake file under tests/
# (test_pacing.cpp once fell out of the list above and its cases silently stopped running).
function(fjr_targets_under dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    fjr_targets_under(${sub} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
fjr_targets_under(${CMAKE_CURRENT_SOURCE_DIR} fjr_test_targets)
set(fjr_registered_sources "")
foreach(t ${fjr_test_targets})
  get_target_property(srcs ${t} SOURCES)
  get_target_property(tdir ${t} SOURCE_DIR)
  foreach(src ${srcs})
    get_filename_component(abs ${src} ABSOLUTE BASE_DIR ${tdir})
    list(APPEND fjr_registered_sources ${abs})
  endforeach()
endforeach()
file(GLOB_RECURSE fjr_cmake_files ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
set(fjr_cmake_text "")
foreach(f ${fjr_cmake_files})
  file(READ ${f} text)
  string(APPEND fjr_cmake_text "${text}")
endforeach()
file(GLOB_RECURSE fjr_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py ${CMAKE_CURRENT_SOURCE_DIR}/test_*.sh)
foreach(f ${fjr_test_files})
  get_filename_component(name ${f} NAME)
  if(f MATCHES "\\.cpp$")
    if(FJR_WITH_DDS OR NOT f MATCHES "/(dds|interop|ros2)/")
      list(FIND fjr_registered_sources ${f} found)
      if(found EQUAL -1)
        message(FATAL_ERROR "tests: ${f} is not a source of any test target: register it")
      endif()
    endif()
  else()
    string(FIND "${fjr_cmake_text}" "${name}" found)
    if(found EQUAL -1)
      message(FATAL_ERROR "tests: no CMake file under tests/ runs ${name}: register it")
    endif()
  endif()
endforeach()
