dvs_add_test(core_model_tests
  SOURCES model_test.cpp rotation_flow_test.cpp
  LIBS dvs_core
  LABELS core)

dvs_add_test(core_model_weights_tests
  SOURCES bundled_weights_test.cpp
  LIBS dvs_core
  LABELS core)

dvs_add_test(core_model_weights_search_tests
  SOURCES weights_search_test.cpp
  LIBS dvs_core
  LABELS core)
