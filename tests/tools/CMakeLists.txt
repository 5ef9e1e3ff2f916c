# The tools' command lines: the shared CLI layer, and every tool run as a user runs it.
dvs_add_test(tools_cli_layer_tests
  SOURCES cli_layer_test.cpp
  LIBS dvs_tool_cli
  LABELS tools)

# The tools themselves are spawned: not in a cross build, whose test binaries run under an
# emulator that cannot start the tools in turn. One ctest entry per test suite, so that ctest -j
# spreads the tool runs over the cores.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(tools_bad_input_tests tools_bad_input_test.cpp)
  target_link_libraries(tools_bad_input_tests PRIVATE GTest::gtest_main dvs_warnings)
  set(_dvs_spawned dvs_sysinfo dvs_capture_example)
  set(_dvs_suites ToolConventions)
  target_compile_definitions(tools_bad_input_tests PRIVATE
    DVS_SYSINFO_EXE="$<TARGET_FILE:dvs_sysinfo>"
    DVS_CAPTURE_EXAMPLE_EXE="$<TARGET_FILE:dvs_capture_example>")
  if(TARGET dvs_run)
    target_link_libraries(tools_bad_input_tests PRIVATE dvs::json dvs_engine)
    list(APPEND _dvs_spawned dvs_run dvs_train dvs_synth dvs_eval dvs_sync)
    list(APPEND _dvs_suites DvsRunBadInput DvsSynthBadInput DvsSynthRerun DvsTrainBadInput
                DvsTrainResume DvsTrainClipAndCorruption DvsTrainGaussianBase DvsEvalBadInput DvsEvalJson
                DvsSyncBadInput DvsLensOptions)
    target_compile_definitions(tools_bad_input_tests PRIVATE
      DVS_RUN_EXE="$<TARGET_FILE:dvs_run>" DVS_TRAIN_EXE="$<TARGET_FILE:dvs_train>"
      DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>" DVS_EVAL_EXE="$<TARGET_FILE:dvs_eval>"
      DVS_SYNC_EXE="$<TARGET_FILE:dvs_sync>" DVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  endif()
  add_dependencies(tools_bad_input_tests ${_dvs_spawned})
  foreach(suite IN LISTS _dvs_suites)
    add_test(NAME tools_bad_input_tests.${suite}
             COMMAND tools_bad_input_tests --gtest_brief=1 --gtest_filter=${suite}.*)
    set_tests_properties(tools_bad_input_tests.${suite} PROPERTIES LABELS tools)
  endforeach()
endif()

# Issue 32's cases, each tool run as a user runs it: no output replaces an input, a file the run
# reads, a device or an existing file without -y; a full disk keeps the old file; reads without
# end (/dev/zero, FIFOs, huge files) are refused before they are read.
if(NOT CMAKE_CROSSCOMPILING AND TARGET dvs_run)
  add_executable(tools_output_rules_tests tools_output_rules_test.cpp)
  target_link_libraries(tools_output_rules_tests PRIVATE GTest::gtest_main dvs_warnings)
  target_compile_definitions(tools_output_rules_tests PRIVATE
    DVS_RUN_EXE="$<TARGET_FILE:dvs_run>" DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>"
    DVS_EVAL_EXE="$<TARGET_FILE:dvs_eval>" DVS_SYNC_EXE="$<TARGET_FILE:dvs_sync>"
    DVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" DVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(tools_output_rules_tests dvs_run dvs_synth dvs_eval dvs_sync)
  foreach(suite OutputRulesSync OutputRulesEval OutputRulesRun OutputRulesFullDisk BoundedReads
                SilentlyIgnored)
    add_test(NAME tools_output_rules_tests.${suite}
             COMMAND tools_output_rules_tests --gtest_brief=1 --gtest_filter=${suite}.*)
    set_tests_properties(tools_output_rules_tests.${suite} PROPERTIES LABELS tools)
  endforeach()
endif()

# dvs_train's outputs (issue 32's dvs_train cases), the tool run as a user runs it.
if(NOT CMAKE_CROSSCOMPILING AND TARGET dvs_train)
  add_executable(tools_train_output_tests train_output_rules_test.cpp)
  target_link_libraries(tools_train_output_tests PRIVATE GTest::gtest_main dvs_warnings)
  target_compile_definitions(tools_train_output_tests PRIVATE
    DVS_TRAIN_EXE="$<TARGET_FILE:dvs_train>" DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>")
  add_dependencies(tools_train_output_tests dvs_train dvs_synth)
  add_test(NAME tools_train_output_tests COMMAND tools_train_output_tests --gtest_brief=1)
  set_tests_properties(tools_train_output_tests PROPERTIES LABELS tools)
endif()

# Issue 32 items 2 and 4, each tool run as a user runs it: numbers that describe no camera are
# refused before any work, relative to the video; dvs_sync and --time-offset-ms auto write or
# apply only what they measured.
if(NOT CMAKE_CROSSCOMPILING AND TARGET dvs_run)
  add_executable(tools_plausibility_tests tools_plausibility_test.cpp)
  target_link_libraries(tools_plausibility_tests PRIVATE GTest::gtest_main dvs_warnings)
  target_compile_definitions(tools_plausibility_tests PRIVATE
    DVS_RUN_EXE="$<TARGET_FILE:dvs_run>" DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>"
    DVS_SYNC_EXE="$<TARGET_FILE:dvs_sync>" DVS_EVAL_EXE="$<TARGET_FILE:dvs_eval>"
    DVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" DVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(tools_plausibility_tests dvs_run dvs_synth dvs_sync dvs_eval)
  foreach(suite PlausibilityCalibration PlausibilityOptions PlausibilityGcsv PlausibilityLens
                PlausibilityWeights PlausibilityHorizonLock NoGuessesSync NoGuessesAutoOffset)
    add_test(NAME tools_plausibility_tests.${suite}
             COMMAND tools_plausibility_tests --gtest_brief=1 --gtest_filter=${suite}.*)
    set_tests_properties(tools_plausibility_tests.${suite} PROPERTIES LABELS tools)
  endforeach()
endif()
