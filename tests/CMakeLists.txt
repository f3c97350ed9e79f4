include(GoogleTest)
# Every unit test file is its own executable over the pure-logic libraries.
set(FJR_UNIT_TESTS test_controller test_core test_ensemble test_episode_observer test_optimizer
                   test_output test_paper test_plant test_reference test_scenario test_text)
foreach(name ${FJR_UNIT_TESTS})
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE fjr_runtime fjr_optimizer GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
  fjr_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
endforeach()
if(FJR_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(FJR_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/interop/CMakeLists.txt)
  add_subdirectory(interop)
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
