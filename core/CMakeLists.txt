add_library(fjr_core STATIC effects.cpp input_error.cpp pacing.cpp random.cpp ros2_namespace.cpp scheduling.cpp spec.cpp stop.cpp time_grid.cpp text.cpp uncertainty.cpp)
target_include_directories(fjr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
fjr_target_warnings(fjr_core)
