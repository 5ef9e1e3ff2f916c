# libFuzzer targets, one per parser: fuzz_<name> built from <name>_fuzz.cpp. Seeds for a target
# live in corpus/<name>/; .ci/run's fuzz stage runs every target for a fixed time.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DVS_FUZZ needs clang (CXX=clang++)")
endif()
function(dvs_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} ${ARG_SOURCES})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
endfunction()
