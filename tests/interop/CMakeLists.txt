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
  set(FJR_OBSERVER_BIN $<TARGET_FILE:fjr-cyclone-observer>)
else()
  set(FJR_OBSERVER_BIN "")
endif()
