# Installs the build tree BUILD into a fresh PREFIX and checks the layout the launcher and the
# Docker image rely on: programs in bin/, the plot script, scenarios and profiles in share/fjr/,
# and an installed scenario whose relative dds.profile resolves inside the prefix.
#   cmake -DBUILD=... -DPREFIX=... -P check_install_layout.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
foreach(f bin/fjr bin/fjr-plant bin/fjr-reference bin/fjr-controller bin/fjr-optimizer bin/fjr-listen
          share/fjr/plot_run.py share/fjr/paper_report.py share/fjr/scenarios/paper_r10.yaml
          share/fjr/scenarios/compose_r10.yaml share/fjr/profiles/fastdds_compose.xml)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "missing after install: ${f}")
  endif()
endforeach()
execute_process(COMMAND ${PREFIX}/bin/fjr validate ${PREFIX}/share/fjr/scenarios/compose_r10.yaml
                RESULT_VARIABLE rc OUTPUT_VARIABLE resolved ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed fjr validate of the installed compose_r10.yaml failed: ${err}")
endif()
if(NOT resolved MATCHES "${PREFIX}/share/fjr/profiles/fastdds_compose.xml")
  message(FATAL_ERROR "the installed scenario's profile does not resolve inside the prefix:\n${resolved}")
endif()
file(REMOVE_RECURSE ${PREFIX})
message(STATUS "install layout ok under ${PREFIX}")
