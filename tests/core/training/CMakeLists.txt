dvs_add_test(core_training_tests
  SOURCES training_test.cpp gyro_corruption_test.cpp residual_flow_training_test.cpp
  LIBS dvs_core
  LABELS core)
