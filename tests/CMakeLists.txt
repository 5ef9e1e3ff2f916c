# dvs_add_test(<name> SOURCES <file>... LIBS <target>... [LABELS <label>...])
# One GoogleTest binary = one ctest test; in a cross build ctest runs it under the emulator.
function(dvs_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main dvs_warnings)
  target_compile_definitions(${name} PRIVATE DVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
                                             DVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

add_subdirectory(engine)
add_subdirectory(core)
if(DVS_WITH_OPENCV)
  add_subdirectory(video)
endif()
