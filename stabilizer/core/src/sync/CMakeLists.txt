target_sources(dvs_core PRIVATE
  match_file.cpp
  sync_evidence.cpp
  time_sync.cpp
)
# GCC 12's false -Wrestrict in std::string operator+ (GCC bug 105651), as in src/sensors.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(match_file.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/stabilizer/core
                              PROPERTIES COMPILE_OPTIONS -Wno-restrict)
endif()
