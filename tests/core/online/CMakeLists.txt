dvs_add_test(core_online_tests
  SOURCES online_stabilizer_test.cpp crop_margin_test.cpp learned_residual_test.cpp
          frame_coverage_test.cpp
  LIBS dvs_core
  LABELS core)
