# Google Benchmark microbenchmarks. Run them from a Release build; the side-by-side comparison
# scripts beside them call these binaries.
function(dvs_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark dvs_warnings)
endfunction()

foreach(area engine core/rotation core/sensors video real_motion)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    if((area STREQUAL "video" OR area STREQUAL "real_motion") AND NOT DVS_WITH_OPENCV)
      continue()
    endif()
    add_subdirectory(${area})
  endif()
endforeach()
