# libdvs_engine: tensors, kernels (reference + SIMD), autodiff, optimizers, weight files.
# Depends on xsimd and the standard library only.
add_library(dvs_engine ${DVS_LIBRARY_TYPE}
  src/simd/level.cpp
  src/kernels/dot.cpp
  src/core/tensor.cpp
  src/core/arena.cpp
  src/ops/conv.cpp
  src/ops/conv_reference.cpp
  src/ops/pool.cpp
  src/ops/pool_reference.cpp
  src/ops/elementwise.cpp
  src/ops/elementwise_reference.cpp
  src/ops/linear.cpp
  src/ops/linear_reference.cpp
  src/ops/lstm.cpp
  src/ops/lstm_reference.cpp
  src/ops/gemm.cpp
  src/ops/gemm_reference.cpp
  src/ops/kernel_table.cpp
  src/autodiff/tape.cpp
  src/nn/init.cpp
  src/nn/layers.cpp
  src/nn/network.cpp
  src/io/bounded_read.cpp
  src/io/weights_file.cpp
  src/optim/optimizers.cpp
)
# Kernel sources: compiled once per instruction set. They hold only raw-pointer loops over xsimd
# and explicit specializations, so no inline function compiled with AVX flags can be shared with
# (and picked by the linker for) the baseline path.
dvs_add_simd_kernels(dvs_engine
  src/kernels/dot.kernel.cpp
  src/ops/conv.kernel.cpp
  src/ops/conv_sparse.kernel.cpp
  src/ops/pool.kernel.cpp
  src/ops/elementwise.kernel.cpp
  src/ops/linear.kernel.cpp
  src/ops/lstm.kernel.cpp
  src/ops/gemm.kernel.cpp
)
# Test-only: DVS_FAULT_KERNEL=<name> then negates one backward kernel's output (src/ops/fault.hpp),
# to show that the tests catch a broken kernel. Never on in a normal or CI build.
option(DVS_FAULT_INJECTION "test-only: let DVS_FAULT_KERNEL=<name> break a backward kernel" OFF)
if(DVS_FAULT_INJECTION)
  target_compile_definitions(dvs_engine PRIVATE DVS_FAULT_INJECTION=1)
endif()
dvs_library(dvs_engine engine)
target_include_directories(dvs_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
dvs_version_header(dvs_engine)  # dvs/version.hpp
target_link_libraries(dvs_engine PUBLIC dvs::xsimd PRIVATE $<BUILD_INTERFACE:dvs_warnings>)
