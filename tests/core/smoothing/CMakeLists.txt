dvs_add_test(core_smoothing_tests
  SOURCES baselines_test.cpp pose_path_test.cpp camera_path_csv_test.cpp path_quality_test.cpp
  LIBS dvs_core
  LABELS core)
