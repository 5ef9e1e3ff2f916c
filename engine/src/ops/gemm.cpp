#include "dvs/engine/ops/gemm.hpp"

#include <stdexcept>
#include <string>

#include "dvs/engine/simd/dispatch.hpp"
#include "kernels.hpp"

namespace dvs::engine::ops {

std::size_t gemm_scratch_floats(const GemmShape& s) {
  return std::size_t(s.depth > 0 ? s.depth : 0) * kernels::kGemmMaxLanes;
}

namespace {
void gemm(const char* what, const GemmShape& s, const float* a, std::size_t a_row,
          std::size_t a_col, const float* b, std::size_t ldb, float* c, std::size_t ldc,
          float* scratch, simd::Level level, bool accumulate) {
  if (s.m < 0 || s.n < 0 || s.depth < 0) {
    throw std::invalid_argument(std::string(what) + ": negative size");
  }
  simd::with_level(level, [&](auto l) {
    kernels::Gemm<l.value>::product(s.m, s.n, s.depth, a, a_row, a_col, b, ldb, c, ldc, scratch,
                                    accumulate);
  });
}
}  // namespace

void gemm_accumulate(const GemmShape& s, const float* a, std::size_t a_row, std::size_t a_col,
                     const float* b, std::size_t ldb, float* c, std::size_t ldc, float* scratch,
                     simd::Level level) {
  gemm("gemm_accumulate", s, a, a_row, a_col, b, ldb, c, ldc, scratch, level, true);
}

void gemm_store(const GemmShape& s, const float* a, std::size_t a_row, std::size_t a_col,
                const float* b, std::size_t ldb, float* c, std::size_t ldc, float* scratch,
                simd::Level level) {
  gemm("gemm_store", s, a, a_row, a_col, b, ldb, c, ldc, scratch, level, false);
}

}  // namespace dvs::engine::ops
