dvs_add_test(core_quaternion_tests
  SOURCES quaternion_test.cpp
  LIBS dvs_core
  LABELS core)
