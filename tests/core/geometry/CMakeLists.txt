dvs_add_test(core_geometry_tests
  SOURCES
    fixed_quat_test.cpp
  LIBS dvs_core
  LABELS core)
