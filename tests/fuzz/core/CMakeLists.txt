# One libFuzzer target per text parser of dvs_core's sensors area.
foreach(parser sensors_phone sensors_gcsv sensors_plain_csv sensors_paper sensors_flo)
  dvs_add_fuzzer(${parser} SOURCES fuzz_${parser}.cpp LIBS dvs_core)
endforeach()
