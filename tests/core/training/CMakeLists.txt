dvs_add_test(core_training_tests
  SOURCES training_test.cpp gyro_corruption_test.cpp residual_flow_training_test.cpp
          input_window_test.cpp flow_cache_test.cpp training_run_test.cpp
  LIBS dvs_core
  LABELS core)
# input_window_test reads the shipped dvs_gauss1s.dvsw's header (its Gaussian base).
target_compile_definitions(core_training_tests PRIVATE
  DVS_SOURCE_WEIGHTS_DIR="${PROJECT_SOURCE_DIR}/weights")
