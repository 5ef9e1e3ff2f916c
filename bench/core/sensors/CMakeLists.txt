dvs_add_bench(bench_sensors_parse SOURCES parse_bench.cpp LIBS dvs_core)
