dvs_add_test(core_mesh_tests
  SOURCES
    warp_mesh_test.cpp
    fixed_mesh_test.cpp
  LIBS dvs_core
  LABELS core)
