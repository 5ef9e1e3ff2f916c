dvs_add_test(core_losses_tests
  SOURCES losses_test.cpp
  LIBS dvs_core
  LABELS core)
