# ROS 2 (docs/ros2.md): a ROS 2-style Cyclone DDS subscriber (types from its own IDL,
# ros2_msgs_cyclone.idl) records the mirror of a paper run; the MCAP recording read by readers
# fjr did not write (tools/mcap-check); the package's URDF checked by check_urdf.
find_package(CycloneDDS CONFIG QUIET)
if(CycloneDDS_FOUND AND TARGET fjr)
  enable_language(C)
  idlc_generate(TARGET fjr_ros2_cyclone_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msgs_cyclone.idl)
  add_executable(fjr-ros2-reader ros2_style_reader.c)
  target_link_libraries(fjr-ros2-reader PRIVATE fjr_ros2_cyclone_types CycloneDDS::ddsc)
  target_compile_options(fjr-ros2-reader PRIVATE -Wall -Wextra)
  target_include_directories(fjr-ros2-reader PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
  set(FJR_ROS2_READER_BIN $<TARGET_FILE:fjr-ros2-reader>)
  # A robot that speaks ROS 2 (fjr's plant library, Cyclone DDS) and a ROS 2-style PD
  # controller (Cyclone DDS): the other sides of `fjr run --ros2-robot` and `fjr-plant --ros2`.
  add_executable(fjr-ros2-test-robot ros2_test_robot.cpp)
  target_link_libraries(fjr-ros2-test-robot PRIVATE fjr_ros2_cyclone_types CycloneDDS::ddsc
                                                    fjr_config fjr_plant)
  target_include_directories(fjr-ros2-test-robot PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
  fjr_target_warnings(fjr-ros2-test-robot)
  add_executable(fjr-ros2-pd-controller ros2_pd_controller.c)
  target_link_libraries(fjr-ros2-pd-controller PRIVATE fjr_ros2_cyclone_types CycloneDDS::ddsc m)
  target_compile_options(fjr-ros2-pd-controller PRIVATE -Wall -Wextra)
  target_include_directories(fjr-ros2-pd-controller PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
  set(FJR_ROS2_ROBOT_BIN $<TARGET_FILE:fjr-ros2-test-robot>)
  set(FJR_ROS2_PD_BIN $<TARGET_FILE:fjr-ros2-pd-controller>)
else()
  set(FJR_ROS2_READER_BIN "")
  set(FJR_ROS2_ROBOT_BIN "")
  set(FJR_ROS2_PD_BIN "")
endif()
find_program(FJR_PYTHON3_ROS2 python3 REQUIRED)
# fjr's lane on domain 222, the ROS 2 mirror on 220 (ROS_DOMAIN_ID).
add_test(NAME ros2.MirrorOfAPaperRunIsReadBitForBitAndChangesNoBit
         COMMAND ${FJR_PYTHON3_ROS2} ${CMAKE_CURRENT_SOURCE_DIR}/test_ros2_mirror.py
                 $<TARGET_FILE:fjr> "${FJR_ROS2_READER_BIN}" ${FJR_SOURCE_ROOT} 222 220)
set_tests_properties(ros2.MirrorOfAPaperRunIsReadBitForBitAndChangesNoBit PROPERTIES
                     TIMEOUT 300 LABELS "dds;interop;ros2" SKIP_RETURN_CODE 77)
add_test(NAME ros2.McapRecordingReadByExternalReaders
         COMMAND ${FJR_PYTHON3_ROS2} ${CMAKE_CURRENT_SOURCE_DIR}/test_mcap_record.py
                 $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT})
set_tests_properties(ros2.McapRecordingReadByExternalReaders PROPERTIES
                     TIMEOUT 240 LABELS "ros2" SKIP_RETURN_CODE 77)
find_program(FJR_CHECK_URDF check_urdf)
if(NOT FJR_CHECK_URDF)
  set(FJR_CHECK_URDF "")
endif()
add_test(NAME ros2.UrdfParsesAndHasTheScenarioInertias
         COMMAND ${FJR_PYTHON3_ROS2} ${CMAKE_CURRENT_SOURCE_DIR}/test_urdf.py ${FJR_SOURCE_ROOT}
                 "${FJR_CHECK_URDF}")
set_tests_properties(ros2.UrdfParsesAndHasTheScenarioInertias PROPERTIES
                     TIMEOUT 60 LABELS "unit;ros2" SKIP_RETURN_CODE 77)
add_executable(test_ros2_unit test_ros2_unit.cpp)
target_link_libraries(test_ros2_unit PRIVATE fjr_ros2 GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_ros2_unit)
gtest_discover_tests(test_ros2_unit DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS "unit;ros2")
# ROS 2 robots (docs/ros2.md): fjr run --ros2-robot driving the Cyclone robot (ROS 2 domain
# 100) and losing it (101); fjr-plant --ros2 driven by the Cyclone PD controller (102) and by
# fjr run --ros2-robot (103); the robot across a veth (104). Not 240-249: a DDS domain id above 232 has no UDP ports.
foreach(case_domain
        "RobotDrivenByFjrRunTracksLikeTheInProcessRun:robot:100"
        "RobotThatStopsPublishingEndsTheRunPeerLostNamingTheTopic:peer_lost:101"
        "FjrPlantAsRos2RobotIsDrivenByARos2StyleController:plant_pd:102"
        "FjrRunDrivesFjrPlantOverRos2LikeTheInProcessRun:closed_loop:103"
        "RobotInAnotherNetworkNamespaceIsDrivenAcrossAVeth:veth:104"
        "Ros2RobotInputErrorsAreOneLineAndExit2:usage:103")
  string(REPLACE ":" ";" case_domain "${case_domain}")
  list(GET case_domain 0 case)
  list(GET case_domain 1 what)
  list(GET case_domain 2 dom)
  add_test(NAME ros2.${case}
           COMMAND ${FJR_PYTHON3_ROS2} ${CMAKE_CURRENT_SOURCE_DIR}/test_ros2_robot.py ${what}
                   $<TARGET_FILE:fjr> $<TARGET_FILE:fjr-plant> "${FJR_ROS2_ROBOT_BIN}"
                   "${FJR_ROS2_PD_BIN}" ${FJR_SOURCE_ROOT} ${dom})
  set_tests_properties(ros2.${case} PROPERTIES TIMEOUT 120 LABELS "dds;interop;ros2"
                       SKIP_RETURN_CODE 77)
endforeach()
# No participant in it: the refusals come before any.
set_tests_properties(ros2.Ros2RobotInputErrorsAreOneLineAndExit2 PROPERTIES LABELS "cli;ros2")
add_executable(test_ros2_robot_unit test_ros2_robot_unit.cpp)
target_link_libraries(test_ros2_robot_unit PRIVATE fjr_lane GTest::gtest GTest::gtest_main)
fjr_target_warnings(test_ros2_robot_unit)
gtest_discover_tests(test_ros2_robot_unit DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 60 LABELS "unit;ros2")
