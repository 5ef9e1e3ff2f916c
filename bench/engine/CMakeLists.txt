dvs_add_bench(bench_engine_kernels SOURCES dot_bench.cpp LIBS dvs_engine)

# Every layer of the design network at its real shapes, the whole step, and the FMA peak they
# are measured against (in the same binary). bench/compare_pytorch.sh drives it.
dvs_add_bench(bench_engine_layers SOURCES layers_bench.cpp LIBS dvs_engine)
target_include_directories(bench_engine_layers PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
dvs_add_simd_kernels(bench_engine_layers fma_peak.kernel.cpp)
target_link_libraries(bench_engine_layers PRIVATE Threads::Threads)  # the train/ benchmarks

# Max-pool backward: the reference scatter against the kernel at every level.
dvs_add_bench(bench_engine_pool SOURCES pool_bench.cpp LIBS dvs_engine)
