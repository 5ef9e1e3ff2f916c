target_sources(dvs_core PRIVATE
  axis_map.cpp
  flo.cpp
  gcsv_reader.cpp
  gcsv_writer.cpp
  paper_dataset_reader.cpp
  paper_dataset_writer.cpp
  phone_capture.cpp
  plain_csv.cpp
  plausibility.cpp
  sensor_error.cpp
  sensor_log.cpp
  sensor_log_builder.cpp
  text_fields.cpp
)
# GCC 12 reports a false -Wrestrict inside std::string's operator+ (GCC bug 105651) for
# `"literal" + std::string(...)`, which message building here does throughout.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(
    axis_map.cpp flo.cpp gcsv_reader.cpp gcsv_writer.cpp paper_dataset_reader.cpp
    paper_dataset_writer.cpp phone_capture.cpp plain_csv.cpp plausibility.cpp sensor_error.cpp
    sensor_log.cpp sensor_log_builder.cpp text_fields.cpp
    DIRECTORY ${PROJECT_SOURCE_DIR}/stabilizer/core
    PROPERTIES COMPILE_OPTIONS -Wno-restrict)
endif()
# GoPro GPMF (the KLV parser, its telemetry, the log open_recording applies): one folder, as
# sensors/ holds its limit of files directly.
target_sources(dvs_core PRIVATE
  gpmf/gpmf_klv.cpp
  gpmf/gpmf_telemetry.cpp
  gpmf/gpmf_log.cpp
  gpmf/gpmf_undo.cpp
)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(gpmf/gpmf_klv.cpp gpmf/gpmf_telemetry.cpp gpmf/gpmf_log.cpp
    gpmf/gpmf_undo.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/stabilizer/core
    PROPERTIES COMPILE_OPTIONS -Wno-restrict)
endif()
