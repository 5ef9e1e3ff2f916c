# ctest's package_add_subdirectory, run as cmake -P: configures tests/package/subproject (a parent
# that add_subdirectory()s dvs) in a fresh temporary folder with its own Release flags and no
# build type; the parent's CMakeLists.txt fails the configure on any violation.
# Inputs (-D): SOURCE_DIR GENERATOR MAKE_PROGRAM CXX WITH_VIDEO
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND mktemp -d --tmpdir dvs_subproject_test.XXXXXX OUTPUT_VARIABLE tmp
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT IS_DIRECTORY "${tmp}")
  message(FATAL_ERROR "subproject test: mktemp -d failed")
endif()
set(args -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DDVS_SOURCE_DIR=${SOURCE_DIR}
         "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DPARENT_FLAGS" -DDVS_WITH_OPENCV=${WITH_VIDEO})
if(MAKE_PROGRAM)
  list(APPEND args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/subproject -B ${tmp}
                ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE ${tmp})
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "subproject test: the parent project failed to configure:\n${out}\n${err}")
endif()
message(STATUS "subproject test: embedded dvs configured with tests/bench/install OFF, the "
               "parent's flags and build type untouched")
