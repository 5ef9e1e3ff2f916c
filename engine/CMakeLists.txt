# libdvs_engine: tensors, kernels (reference + SIMD), autodiff, optimizers, weight files.
# Depends on xsimd and the standard library only.
add_library(dvs_engine STATIC
  src/simd/level.cpp
  src/kernels/dot.cpp
)
dvs_add_simd_kernels(dvs_engine
  src/kernels/dot.kernel.cpp
)
target_include_directories(dvs_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dvs_engine PUBLIC dvs::xsimd PRIVATE dvs_warnings)
