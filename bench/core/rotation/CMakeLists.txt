dvs_add_bench(bench_core_rotation SOURCES rotation_bench.cpp LIBS dvs_core)
