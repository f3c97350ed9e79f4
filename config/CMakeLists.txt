# Scenario files: the aggregate, parsing (YAML), validation, command-line overrides, the
# resolved file and the YAML diff. Below runtime/ (which links it); needs no DDS and no NLopt.
add_library(fjr_config STATIC detail.cpp diff.cpp objective.cpp overrides.cpp parse.cpp
                             effects_read.cpp resolved.cpp sweep.cpp validate.cpp
                             yaml_read.cpp)
target_include_directories(fjr_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_config PUBLIC fjr_plant PRIVATE yaml-cpp)
fjr_target_warnings(fjr_config)
