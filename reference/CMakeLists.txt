add_library(fjr_reference STATIC reference.cpp)
target_include_directories(fjr_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
fjr_target_warnings(fjr_reference)
target_link_libraries(fjr_reference PUBLIC fjr_core)
