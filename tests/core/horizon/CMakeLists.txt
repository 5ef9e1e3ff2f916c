dvs_add_test(core_horizon_tests
  SOURCES horizon_test.cpp real_accelerometer_test.cpp
  LIBS dvs_core
  LABELS core)
