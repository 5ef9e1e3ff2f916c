#pragma once

#include <cstddef>

#include "dvs/engine/simd/level.hpp"

namespace dvs::engine::ops {

// y = max(x, 0). In place (y == x) is allowed.
void relu_forward_reference(const float* x, float* y, std::size_t n);
// dx += dy where y > 0 (y is the forward output).
void relu_backward_reference(const float* y, const float* dy, float* dx, std::size_t n);
void relu_forward(const float* x, float* y, std::size_t n, simd::Level level = simd::best_level());
void relu_backward(const float* y, const float* dy, float* dx, std::size_t n,
                   simd::Level level = simd::best_level());

// Feature concat of [rows][na] and [rows][nb] into [rows][na+nb].
void concat_forward_reference(const float* a, std::size_t na, const float* b, std::size_t nb,
                              float* y, std::size_t rows);
// da += dy[:, :na], db += dy[:, na:] (each nullable).
void concat_backward_reference(const float* dy, std::size_t na, std::size_t nb, float* da,
                               float* db, std::size_t rows);
void concat_forward(const float* a, std::size_t na, const float* b, std::size_t nb, float* y,
                    std::size_t rows, simd::Level level = simd::best_level());
void concat_backward(const float* dy, std::size_t na, std::size_t nb, float* da, float* db,
                     std::size_t rows, simd::Level level = simd::best_level());

// Quaternion normalisation of `rows` quaternions (4 floats each): y = q/|q|, or y = q when
// |q| < kQuatNormEpsilon (the identity map, so its gradient is the identity too). The reference
// computes in double; the optimized version in float, vectorized across rows (each lane one
// row), within a few ulp of it (|q| up to ~1e19, where the float sum of squares overflows).
inline constexpr float kQuatNormEpsilon = 1e-6f;
void quat_normalize_forward_reference(const float* q, float* y, std::size_t rows);
// dq += J^T dy with J = (I - y y^T)/|q| (or I below the threshold).
void quat_normalize_backward_reference(const float* q, const float* dy, float* dq,
                                       std::size_t rows);
void quat_normalize_forward(const float* q, float* y, std::size_t rows,
                            simd::Level level = simd::best_level());
void quat_normalize_backward(const float* q, const float* dy, float* dq, std::size_t rows,
                             simd::Level level = simd::best_level());

}  // namespace dvs::engine::ops
