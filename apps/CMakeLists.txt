# `fjr security init`'s key generation, beside its command; the tests make their folders with it.
if(TARGET fjr_dds)
  add_library(fjr_security_init STATIC ${CMAKE_CURRENT_SOURCE_DIR}/security_init.cpp)
  target_include_directories(fjr_security_init PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fjr_security_init PUBLIC fjr_dds)
  fjr_target_warnings(fjr_security_init)
endif()
add_executable(fjr fjr_main.cpp fmu_command.cpp paper_command.cpp sweep_command.cpp)
target_compile_definitions(fjr PRIVATE FJR_SOURCE_ROOT="${FJR_SOURCE_ROOT}")  # paper_command.cpp
target_link_libraries(fjr PRIVATE fjr_runtime fjr_optimizer fjr_fmi)
if(FJR_WITH_DDS AND TARGET fjr_launch AND EXISTS ${FJR_SOURCE_ROOT}/launch/fjr/launch/launcher.hpp)
  target_link_libraries(fjr PRIVATE fjr_launch fjr_security_init)
  target_compile_definitions(fjr PRIVATE FJR_WITH_DDS=1)
endif()
fjr_target_warnings(fjr)
install(TARGETS fjr RUNTIME DESTINATION bin)
install(FILES ${FJR_SOURCE_ROOT}/scripts/plot_run.py ${FJR_SOURCE_ROOT}/scripts/paper_report.py
              ${FJR_SOURCE_ROOT}/scripts/plot_sweep.py
        DESTINATION share/fjr)
