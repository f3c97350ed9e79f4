add_library(fjr_controller STATIC backstepping.cpp controller_role.cpp)
target_include_directories(fjr_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
fjr_target_warnings(fjr_controller)
target_link_libraries(fjr_controller PUBLIC fjr_core Eigen3::Eigen)
