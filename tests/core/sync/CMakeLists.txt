dvs_add_test(core_sync_tests
  SOURCES time_sync_test.cpp phone_sync_test.cpp sync_evidence_test.cpp
  LIBS dvs_core
  LABELS core sync)
