# The tools' command lines: the shared CLI layer, and every tool run as a user runs it.
dvs_add_test(tools_cli_layer_tests
  SOURCES cli_layer_test.cpp
  LIBS dvs_tool_cli
  LABELS tools)

# One ctest entry per test suite of SOURCE, the suites read from the source itself so that a new
# suite cannot be left out of ctest (two were, MisleadingWording and DvsRunPredictors, while the
# lists were written by hand). A suite that the build leaves out (#ifdef) runs no test and passes.
function(dvs_add_suite_tests target source)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
  file(STRINGS ${source} lines REGEX "^TEST(_F|_P)?\\(")
  set(suites)
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^TEST(_F|_P)?\\(([A-Za-z0-9_]+),.*" "\\2" suite "${line}")
    list(APPEND suites ${suite})
  endforeach()
  list(REMOVE_DUPLICATES suites)
  foreach(suite IN LISTS suites)
    add_test(NAME ${target}.${suite} COMMAND ${target} --gtest_brief=1 --gtest_filter=${suite}.*)
    set_tests_properties(${target}.${suite} PROPERTIES LABELS tools)
  endforeach()
endfunction()

# The tools themselves are spawned: not in a cross build, whose test binaries run under an
# emulator that cannot start the tools in turn. One ctest entry per test suite, so that ctest -j
# spreads the tool runs over the cores.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(tools_bad_input_tests tools_bad_input_test.cpp)
  target_link_libraries(tools_bad_input_tests PRIVATE GTest::gtest_main dvs_warnings)
  set(_dvs_spawned dvs_sysinfo dvs_capture_example)
  target_compile_definitions(tools_bad_input_tests PRIVATE
    DVS_SYSINFO_EXE="$<TARGET_FILE:dvs_sysinfo>"
    DVS_CAPTURE_EXAMPLE_EXE="$<TARGET_FILE:dvs_capture_example>")
  if(TARGET dvs_run)
    target_link_libraries(tools_bad_input_tests PRIVATE dvs::json dvs_engine)
    list(APPEND _dvs_spawned dvs_run dvs_train dvs_synth dvs_eval dvs_sync)
    target_compile_definitions(tools_bad_input_tests PRIVATE
      DVS_RUN_EXE="$<TARGET_FILE:dvs_run>" DVS_TRAIN_EXE="$<TARGET_FILE:dvs_train>"
      DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>" DVS_EVAL_EXE="$<TARGET_FILE:dvs_eval>"
      DVS_SYNC_EXE="$<TARGET_FILE:dvs_sync>" DVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  endif()
  add_dependencies(tools_bad_input_tests ${_dvs_spawned})
  dvs_add_suite_tests(tools_bad_input_tests ${CMAKE_CURRENT_SOURCE_DIR}/tools_bad_input_test.cpp)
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
  dvs_add_suite_tests(tools_output_rules_tests
                      ${CMAKE_CURRENT_SOURCE_DIR}/tools_output_rules_test.cpp)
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
  dvs_add_suite_tests(tools_plausibility_tests
                      ${CMAKE_CURRENT_SOURCE_DIR}/tools_plausibility_test.cpp)
endif()
