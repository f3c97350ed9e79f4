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
# The network flags, declared once: the same help in `fjr run/optimize/profile` and the nodes.
if(TARGET fjr-plant)
  add_test(NAME CliNetworkFlagsDeclaredOnce
           COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_network_flags.py
                   $<TARGET_FILE:fjr> $<TARGET_FILE:fjr-plant> $<TARGET_FILE:fjr-reference>
                   $<TARGET_FILE:fjr-controller> $<TARGET_FILE:fjr-listen>)
  set_tests_properties(CliNetworkFlagsDeclaredOnce PROPERTIES TIMEOUT 60 LABELS cli)
endif()
# Rough edges a new user hit (issue 13): one ctest case per behaviour, DDS ones on domains 224-226.
set(FJR_ROUGH ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_rough_edges.py)
foreach(case_domain
        "progress_one_line_per_update_off_a_terminal:0"
        "resume_mismatch_names_the_key_before_any_lane:0"
        "run_lanes_refused_in_one_line:0"
        "kill9_leaves_no_scenario_file_in_temp:224"
        "sigterm_node_reported_as_stopped_by_signal:225"
        "step_timeout_message_states_dds_step_timeout:226"
        "sigstop_node_ends_the_run_within_the_status_timeout:223")
  string(REPLACE ":" ";" pair "${case_domain}")
  list(GET pair 0 rough_case)
  list(GET pair 1 rough_domain)
  add_test(NAME CliRough.${rough_case}
           COMMAND ${FJR_PYTHON3} ${FJR_ROUGH} $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} ${rough_case}
                   ${rough_domain})
  set_tests_properties(CliRough.${rough_case} PROPERTIES TIMEOUT 240 LABELS cli)
endforeach()
# summary.json of every command against docs/summary.schema.json (distributed cases on domain 227).
add_test(NAME CliSummariesMatchTheSchema
         COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_summary_schema.py
                 $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} 227)
set_tests_properties(CliSummariesMatchTheSchema PROPERTIES TIMEOUT 400 LABELS cli)
# Inputs that used to escape exit code 2, and text that broke the plots (issue 21, item 5).
set(FJR_INPUTS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_inputs.py)
foreach(inputs_case
        profile_fast_dds_cannot_load_is_refused huge_waits_are_refused
        name_not_utf8_is_refused_before_the_run out_named_like_an_option_gets_its_plots
        tex_in_a_title_is_plotted_literally scheduling_is_validated_and_reported)
  add_test(NAME CliInputs.${inputs_case}
           COMMAND ${FJR_PYTHON3} ${FJR_INPUTS} $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} ${inputs_case})
  set_tests_properties(CliInputs.${inputs_case} PROPERTIES TIMEOUT 240 LABELS cli)
endforeach()
# Every relative link and every file a comment names exists (scripts/check-refs), and the checker
# itself reports the mistakes planted in a tree of its own (so it cannot pass vacuously).
foreach(refs_case "DocsReferencesExist:repository" "DocsReferencesCheckerSelfTest:fixture")
  string(REPLACE ":" ";" refs_pair "${refs_case}")
  list(GET refs_pair 0 refs_name)
  list(GET refs_pair 1 refs_arg)
  add_test(NAME ${refs_name} COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_refs.py
                                     ${FJR_SOURCE_ROOT} ${refs_arg})
  set_tests_properties(${refs_name} PROPERTIES TIMEOUT 60 LABELS unit)
endforeach()
# CLI defects of issue 22 (items 7 and 8): --realtime and --rtf, --version, what --help shows,
# the exit codes, optimising a real-time scenario, the default output folder, plot_run.py
# without matplotlib, the flag a too slow rtf names. No DDS traffic
# (the optimiser case is refused before anything starts).
set(FJR_ISSUE22 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_issue22.py)
set(FJR_ISSUE22_NODES "")
if(FJR_WITH_DDS)
  set(FJR_ISSUE22_NODES $<TARGET_FILE:fjr-plant> $<TARGET_FILE:fjr-reference>
                        $<TARGET_FILE:fjr-controller> $<TARGET_FILE:fjr-optimizer>
                        $<TARGET_FILE:fjr-listen>)
endif()
foreach(issue22_case
        realtime_is_a_flag_and_rtf_its_factor version_on_every_program
        help_hides_test_hooks_and_launcher_flags help_shows_types_and_defaults
        exit_codes_are_distinct optimize_refuses_realtime_pacing default_out_is_out_slash_command
        plot_without_matplotlib_exits_3 rtf_too_slow_names_rtf)
  add_test(NAME CliIssue22.${issue22_case}
           COMMAND ${FJR_PYTHON3} ${FJR_ISSUE22} $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT}
                   ${issue22_case} ${FJR_ISSUE22_NODES})
  set_tests_properties(CliIssue22.${issue22_case} PROPERTIES TIMEOUT 300 LABELS cli)
endforeach()
# fjr optimize and fjr sweep with an FMU as the plant (docs/fmi.md).
foreach(case optimize_against_the_fmu_plant optimize_reaches_the_native_optimum
             sweep_with_the_fmu_plant hand_written_fmu_twin_gives_the_built_in_J
             optimize_against_the_friction_fmu)
  add_test(NAME CliFmuPlant.${case}
           COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_fmu_optimize.py
                   $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT} ${case} ${FJR_FRICTION_FMU_DIR})
  set_tests_properties(CliFmuPlant.${case} PROPERTIES TIMEOUT 300 LABELS cli)
endforeach()
# `fjr fmu export`: modelDescription.xml well formed and under the FMI 2.0 / 3.0 rules.
add_test(NAME CliFmuModelDescription
         COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_fmu_description.py
                 $<TARGET_FILE:fjr> ${FJR_SOURCE_ROOT})
set_tests_properties(CliFmuModelDescription PROPERTIES TIMEOUT 120 LABELS cli)
# `fjr sweep` in process: a point's J is `fjr run`'s, bad values refused first, the plot.
foreach(case sweep_point_equals_a_single_run bad_value_refused_before_anything_runs plot_written
             zip_pairs_the_lists optimize_tunes_each_point_and_runs_it_at_its_gains
             resume_keeps_finished_points interrupted_tuning_resumes gains_best_of_dir)
  add_test(NAME CliSweep.${case}
           COMMAND ${FJR_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_sweep.py $<TARGET_FILE:fjr>
                   ${FJR_SOURCE_ROOT} ${case})
  set_tests_properties(CliSweep.${case} PROPERTIES TIMEOUT 300 LABELS cli)
endforeach()
