# Google Benchmark microbenchmarks. Run them from a Release build; the side-by-side comparison
# scripts beside them call these binaries.
function(dvs_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark dvs_warnings)
endfunction()

add_subdirectory(engine)
