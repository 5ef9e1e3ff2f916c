# Weight-file loader: seeds in tests/fuzz/corpus/weights_file/.
dvs_add_fuzzer(weights_file SOURCES weights_file_fuzz.cpp LIBS dvs_engine)
