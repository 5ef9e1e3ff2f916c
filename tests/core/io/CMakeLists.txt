# The never-lose-a-file rules every output of every tool goes through, and the bounded reads.
dvs_add_test(core_io_tests
  SOURCES output_file_test.cpp
  LIBS dvs_core
  LABELS core)
