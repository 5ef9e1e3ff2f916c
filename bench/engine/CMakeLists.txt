dvs_add_bench(bench_engine_kernels SOURCES dot_bench.cpp LIBS dvs_engine)
