dvs_add_test(core_sensors_tests
  SOURCES
    axis_map_test.cpp
    flo_test.cpp
    gcsv_test.cpp
    gcsv_gyroflow_convention_test.cpp
    paper_dataset_test.cpp
    phone_capture_test.cpp
    plain_csv_test.cpp
    sensor_log_builder_test.cpp
    sensor_log_test.cpp
    text_fields_test.cpp
    gyro_rate_limit_test.cpp
    gpmf_test.cpp
  LIBS dvs_core
  LABELS core sensors)
