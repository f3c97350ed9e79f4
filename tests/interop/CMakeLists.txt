# Interoperability with another DDS vendor: a Cyclone DDS (C API) observer built from
# idl/fjr.idl by Cyclone's own generator records a whole fjr episode. Needs cyclonedds-dev
# (scripts/setup installs it); without it the test says why it is skipped.
find_package(CycloneDDS CONFIG QUIET)
if(CycloneDDS_FOUND AND TARGET fjr)
  enable_language(C)
  idlc_generate(TARGET fjr_cyclone_types FILES ${FJR_SOURCE_ROOT}/idl/fjr.idl)
  add_executable(fjr-cyclone-observer cyclone_observer.c)
  target_link_libraries(fjr-cyclone-observer PRIVATE fjr_cyclone_types CycloneDDS::ddsc)
  target_compile_options(fjr-cyclone-observer PRIVATE -Wall -Wextra)
  target_include_directories(fjr-cyclone-observer PRIVATE ${FJR_SOURCE_ROOT}/tests/support)
  set(FJR_OBSERVER_BIN $<TARGET_FILE:fjr-cyclone-observer>)
else()
  set(FJR_OBSERVER_BIN "")
endif()
find_program(FJR_PYTHON3_INTEROP python3 REQUIRED)
add_test(NAME interop.CycloneObserverRecordsAWholeEpisodeBitForBit
         COMMAND ${FJR_PYTHON3_INTEROP} ${CMAKE_CURRENT_SOURCE_DIR}/test_cyclone_observer.py
                 $<TARGET_FILE:fjr> "${FJR_OBSERVER_BIN}" ${FJR_SOURCE_ROOT} 228)
set_tests_properties(interop.CycloneObserverRecordsAWholeEpisodeBitForBit PROPERTIES
                     TIMEOUT 240 LABELS "dds;interop" SKIP_RETURN_CODE 77)
