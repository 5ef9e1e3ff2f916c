target_sources(dvs_core PRIVATE
  calibration.cpp
  recording.cpp
)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(calibration.cpp recording.cpp
    DIRECTORY ${PROJECT_SOURCE_DIR}/stabilizer/core
    PROPERTIES COMPILE_OPTIONS -Wno-restrict)
endif()
