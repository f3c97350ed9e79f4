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
else()
  set(FJR_ROS2_READER_BIN "")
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
