# Bad input and one good run through the real `fjr` binary (issue 5, "Bad input").
# Each fjr call inside the script is bounded by `timeout`; ctest bounds the whole script.
find_program(FJR_BASH bash REQUIRED)
set(FJR_CLI_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_bad_input.sh)
add_test(NAME CliBadInput
         COMMAND ${FJR_BASH} ${FJR_CLI_SCRIPT} $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} bad)
add_test(NAME CliGoodRun
         COMMAND ${FJR_BASH} ${FJR_CLI_SCRIPT} $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} good)
set_tests_properties(CliBadInput PROPERTIES TIMEOUT 600 LABELS cli)
set_tests_properties(CliGoodRun PROPERTIES TIMEOUT 300 LABELS cli)
# `fjr paper`: the whole paper as one report (continuous, in-process, over DDS on domain 229,
# and the optimum from the paper's gains).
find_program(FJR_PYTHON3 python3 REQUIRED)
add_test(NAME CliPaperReport COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_report.py
                                     $<TARGET_FILE:fjr> 229)
set_tests_properties(CliPaperReport PROPERTIES TIMEOUT 300 LABELS cli)
# What a new user hits: subcommand listing, continuous J beside a sampled one, SIGINT in process.
add_test(NAME CliUserEdges COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_user_edges.py
                                   $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT})
set_tests_properties(CliUserEdges PROPERTIES TIMEOUT 300 LABELS cli)
add_test(NAME CliOutputPathsReachNoShell
         COMMAND ${FJR_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_paths.sh $<TARGET_FILE:fjr>
                 ${FJR_SOURCE_ROOT})
set_tests_properties(CliOutputPathsReachNoShell PROPERTIES TIMEOUT 600 LABELS cli)
