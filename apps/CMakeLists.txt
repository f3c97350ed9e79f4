add_executable(fjr fjr_main.cpp)
target_link_libraries(fjr PRIVATE fjr_runtime)
fjr_target_warnings(fjr)
