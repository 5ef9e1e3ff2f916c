dvs_add_test(core_quaternion_tests
  SOURCES quaternion_test.cpp
  LIBS dvs_core
  LABELS core)

# One folder per area of dvs_core, each with its own CMakeLists.txt.
foreach(area io geometry lens motion mesh sensors recording sync smoothing model losses training online horizon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
