dvs_add_test(video_probe_tests
  SOURCES video_probe_test.cpp
  LIBS dvs_video
  LABELS video)
