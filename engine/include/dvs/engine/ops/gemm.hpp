#pragma once

#include <cstddef>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// C += A B for the backward passes: C [m][n] row-major (stride ldc), B [depth][n] row-major
// (stride ldb), and A(i, k) = a[i * a_row + k * a_col], so one call covers A row-major
// (a_row = lda, a_col = 1: an input gradient dX = dY W) and A stored transposed (a_row = 1,
// a_col = lda: a weight gradient dW = dY^T X over all rows of a clip at once).
struct GemmShape {
  int m = 1, n = 1, depth = 1;
  double flops() const { return 2.0 * m * n * depth; }
};

void gemm_accumulate_reference(const GemmShape& s, const float* a, std::size_t a_row,
                               std::size_t a_col, const float* b, std::size_t ldb, float* c,
                               std::size_t ldc);

// `scratch`: gemm_scratch_floats(s) floats.
std::size_t gemm_scratch_floats(const GemmShape& s);
void gemm_accumulate(const GemmShape& s, const float* a, std::size_t a_row, std::size_t a_col,
                     const float* b, std::size_t ldb, float* c, std::size_t ldc, float* scratch,
                     simd::Level level = simd::best_level());
// C = A B: the same products, stored instead of added (C's old contents are never read), for a
// gradient that is zero before this op (a weight gradient after zero_grad()).
void gemm_store(const GemmShape& s, const float* a, std::size_t a_row, std::size_t a_col,
                const float* b, std::size_t ldb, float* c, std::size_t ldc, float* scratch,
                simd::Level level = simd::best_level());

}  // namespace dvs::engine::ops
