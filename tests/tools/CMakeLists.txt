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
