dvs_add_test(core_recording_tests
  SOURCES recording_test.cpp recording_scale_test.cpp plausibility_test.cpp embedded_log_test.cpp
  LIBS dvs_core
  LABELS core)
