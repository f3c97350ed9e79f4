add_library(fjr_plant STATIC cvode_solver.cpp plant.cpp plant_role.cpp)
target_include_directories(fjr_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
fjr_target_warnings(fjr_plant)
target_link_libraries(fjr_plant PUBLIC fjr_core SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
