add_library(fjr_optimizer STATIC gain_optimizer.cpp optimize_job.cpp)
target_include_directories(fjr_optimizer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjr_optimizer PUBLIC fjr_runtime NLopt::nlopt)
fjr_target_warnings(fjr_optimizer)
