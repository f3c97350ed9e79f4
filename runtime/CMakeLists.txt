# Pure-logic shared runtime: the in-process and continuous runners, outputs.
add_library(fjr_runtime STATIC episode_observer.cpp output.cpp process.cpp robust.cpp runners.cpp)
target_include_directories(fjr_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_runtime PUBLIC fjr_reference fjr_plant fjr_controller fjr_config nlohmann_json::nlohmann_json)
target_compile_definitions(fjr_runtime PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")
fjr_target_warnings(fjr_runtime)
