#include "dvs/engine/ops/gemm.hpp"

namespace dvs::engine::ops {

void gemm_accumulate_reference(const GemmShape& s, const float* a, std::size_t a_row,
                               std::size_t a_col, const float* b, std::size_t ldb, float* c,
                               std::size_t ldc) {
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.n; ++j) {
      float sum = 0.0f;
      for (int k = 0; k < s.depth; ++k) {
        sum += a[std::size_t(i) * a_row + std::size_t(k) * a_col] * b[std::size_t(k) * ldb + j];
      }
      c[std::size_t(i) * ldc + j] += sum;
    }
  }
}

}  // namespace dvs::engine::ops
