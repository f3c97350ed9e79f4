# fmi/: fjr's controller and plant as FMI 2.0 / 3.0 Co-Simulation FMUs (docs/fmi.md).
# The FMU's shared library is built from the role libraries, which must then be
# position-independent; it exports only the fmi2*/fmi3* functions.
find_package(tinyxml2 REQUIRED)
find_package(ZLIB REQUIRED)
set_target_properties(fjr_core fjr_plant fjr_reference fjr_controller
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

# What both the FMU and the exporter need: the variable table and the start-value file.
add_library(fjr_fmi_model STATIC variables.cpp start_values.cpp fmu_model.cpp)
target_include_directories(fjr_fmi_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(fjr_fmi_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(fjr_fmi_model PUBLIC fjr_plant fjr_reference fjr_controller)
fjr_target_warnings(fjr_fmi_model)

# The FMU's library, copied into every .fmu as binaries/<platform>/<modelIdentifier>.so.
add_library(fjr_fmu SHARED fmu_fmi2.cpp fmu_fmi3.cpp)
target_link_libraries(fjr_fmu PRIVATE fjr_fmi_model)
set_target_properties(fjr_fmu PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps/fmu)
target_link_options(fjr_fmu PRIVATE -Wl,--exclude-libs,ALL -Wl,--as-needed -Wl,-Bsymbolic
                    -Wl,--no-undefined)
fjr_target_warnings(fjr_fmu)
install(TARGETS fjr_fmu LIBRARY DESTINATION lib/fjr/fmu)

# The exporter, the importer and the master.
add_library(fjr_fmi STATIC model_description.cpp zip.cpp export.cpp importer.cpp master.cpp
                           fmu_plant.cpp)
target_include_directories(fjr_fmi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_fmi PUBLIC fjr_fmi_model PRIVATE tinyxml2::tinyxml2 ZLIB::ZLIB ${CMAKE_DL_LIBS})
add_dependencies(fjr_fmi fjr_fmu)
fjr_target_warnings(fjr_fmi)
