#pragma once

#include <array>

// Flat double quaternion helpers for the losses (llm.c style: explicit forward and backward on
// plain arrays). A Q4 is (x, y, z, w), Hamilton product, R(p⊗q) = R(p)R(q), as everywhere.
namespace dvs::core::losses {

using Q4 = std::array<double, 4>;
using M3 = std::array<double, 9>;  // row-major 3x3

inline constexpr Q4 kIdentity{0.0, 0.0, 0.0, 1.0};

Q4 qmul(const Q4& a, const Q4& b);
Q4 qconj(const Q4& q);
double qdot(const Q4& a, const Q4& b);
// c = a⊗b, gc = dL/dc: adds dL/da = gc⊗b* and dL/db = a*⊗gc (L(a)^T = L(a*), R(b)^T = R(b*)).
void qmul_backward(const Q4& a, const Q4& b, const Q4& gc, Q4* ga, Q4* gb);

// The rotation matrix as the polynomial of a unit quaternion (used as is for any q, so that the
// gradient below is its exact derivative).
M3 rotation(const Q4& q);
// Adds dL/dq given dL/dR (row-major).
void rotation_backward(const Q4& q, const M3& gR, Q4* gq);

M3 matmul(const M3& a, const M3& b);
M3 transpose(const M3& a);

}  // namespace dvs::core::losses
