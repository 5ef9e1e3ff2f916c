// Compiled once per instruction set by dvs_add_simd_kernels (see arch.hpp for the rules).
#include <algorithm>
#include <cstdint>

#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
static_assert(V <= kGemmMaxLanes);

// Register tile: kMr rows of C x kNr vectors of columns (accumulators + B vectors + one
// broadcast must fit the register file: 32 vector registers on AVX-512 and NEON, 16 elsewhere).
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
constexpr int kMr = 6;
constexpr int kNr = 4;
#else
constexpr int kMr = 4;
constexpr int kNr = 3;
#endif

// A stored (not accumulated) vector of C: where it is a whole aligned vector, a streaming
// store. C is then written without first being read into cache (a 14 MB weight gradient would
// otherwise be read from memory only to be overwritten) and is not read again until the
// optimizer's step. Gemm::product fences after its last tile. (Only the tiles: the rank-1 and
// rank-2 path of a batch-1 step measured 5 % slower with it, its C then being in cache.)
inline void store_result(float* p, const FloatBatch& v) {
#if defined(DVS_SIMD_ARCH_avx512)
  if ((reinterpret_cast<std::uintptr_t>(p) & 63) == 0) {
    _mm512_stream_ps(p, v);
    return;
  }
#elif defined(DVS_SIMD_ARCH_avx2)
  if ((reinterpret_cast<std::uintptr_t>(p) & 31) == 0) {
    _mm256_stream_ps(p, v);
    return;
  }
#endif
  v.store_unaligned(p);
}

// C[i0 + i][j0 + r*V + l] += (or =, without `accumulate`) sum_k A(i0 + i, k) B[k][j0 + r*V + l];
// only the first `cols` columns of the tile are stored (the others are lanes of a packed,
// zero-padded tail).
template <int MR, int NR>
void tile(int depth, const float* a, std::size_t a_row, std::size_t a_col, const float* b,
          std::size_t ldb, float* c, std::size_t ldc, int cols, bool accumulate) {
  FloatBatch acc[MR][NR];
  for (int i = 0; i < MR; ++i) {
    for (int r = 0; r < NR; ++r) {
      acc[i][r] = FloatBatch(0.0f);
    }
  }
  int k = 0;
  if constexpr (MR == 1) {
    // One row (a batch-1 input gradient): the FMA chains of a single row are latency-bound, so
    // even and odd k go to separate sums.
    FloatBatch odd[NR];
    for (int r = 0; r < NR; ++r) {
      odd[r] = FloatBatch(0.0f);
    }
    for (; k + 2 <= depth; k += 2) {
      const float* b0 = b + std::size_t(k) * ldb;
      const float* b1 = b0 + ldb;
      const FloatBatch a0(a[std::size_t(k) * a_col]), a1(a[std::size_t(k + 1) * a_col]);
      for (int r = 0; r < NR; ++r) {
        acc[0][r] = xsimd::fma(a0, FloatBatch::load_unaligned(b0 + r * V), acc[0][r]);
        odd[r] = xsimd::fma(a1, FloatBatch::load_unaligned(b1 + r * V), odd[r]);
      }
    }
    for (int r = 0; r < NR; ++r) {
      acc[0][r] += odd[r];
    }
  }
  for (; k < depth; ++k) {
    const float* bk = b + std::size_t(k) * ldb;
    FloatBatch bv[NR];
    for (int r = 0; r < NR; ++r) {
      bv[r] = FloatBatch::load_unaligned(bk + r * V);
    }
    const float* ak = a + std::size_t(k) * a_col;
    for (int i = 0; i < MR; ++i) {
      const FloatBatch av(ak[std::size_t(i) * a_row]);
      for (int r = 0; r < NR; ++r) {
        acc[i][r] = xsimd::fma(av, bv[r], acc[i][r]);
      }
    }
  }
  for (int i = 0; i < MR; ++i) {
    float* ci = c + std::size_t(i) * ldc;
    for (int r = 0; r < NR; ++r) {
      const int col = r * V;
      if (col + V <= cols) {
        if (accumulate) {
          (FloatBatch::load_unaligned(ci + col) + acc[i][r]).store_unaligned(ci + col);
        } else {
          store_result(ci + col, acc[i][r]);
        }
      } else {
        alignas(64) float tmp[kGemmMaxLanes];
        acc[i][r].store_aligned(tmp);
        for (int l = 0; l < cols - col; ++l) {
          ci[col + l] = accumulate ? ci[col + l] + tmp[l] : tmp[l];
        }
      }
    }
  }
}

template <int NR>
void column_panel(int m, int depth, const float* a, std::size_t a_row, std::size_t a_col,
                  const float* b, std::size_t ldb, float* c, std::size_t ldc, int cols,
                  bool accumulate) {
  int i0 = 0;
  for (; i0 + kMr <= m; i0 += kMr) {
    tile<kMr, NR>(depth, a + std::size_t(i0) * a_row, a_row, a_col, b, ldb,
                  c + std::size_t(i0) * ldc, ldc, cols, accumulate);
  }
  const float* ai = a + std::size_t(i0) * a_row;
  float* ci = c + std::size_t(i0) * ldc;
  switch (m - i0) {
    case 1:
      return tile<1, NR>(depth, ai, a_row, a_col, b, ldb, ci, ldc, cols, accumulate);
    case 2:
      return tile<2, NR>(depth, ai, a_row, a_col, b, ldb, ci, ldc, cols, accumulate);
    case 3:
      return tile<3, NR>(depth, ai, a_row, a_col, b, ldb, ci, ldc, cols, accumulate);
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
    case 4:
      return tile<4, NR>(depth, ai, a_row, a_col, b, ldb, ci, ldc, cols, accumulate);
    case 5:
      return tile<5, NR>(depth, ai, a_row, a_col, b, ldb, ci, ldc, cols, accumulate);
#endif
    default:
      return;
  }
}

}  // namespace

template <>
void Gemm<kLevel>::product(int m, int n, int depth, const float* a, std::size_t a_row,
                           std::size_t a_col, const float* b, std::size_t ldb, float* c,
                           std::size_t ldc, float* scratch, bool accumulate) {
  if (m <= 0 || n <= 0) {
    return;
  }
  if (!accumulate && (depth <= 0 || (depth > 2 && m == 1))) {
    // An empty sum, or one row of C (small): zero it and accumulate.
    for (int i = 0; i < m; ++i) {
      std::fill(c + std::size_t(i) * ldc, c + std::size_t(i) * ldc + n, 0.0f);
    }
    accumulate = true;
  }
  if (depth <= 0) {
    return;
  }
  if (depth <= 2) {
    // A rank-1 or rank-2 update (a per-step weight gradient at batch 1 or 2) is the traffic of C
    // alone: stream each row of C once, in order.
    for (int i = 0; i < m; ++i) {
      float* ci = c + std::size_t(i) * ldc;
      const FloatBatch a0(a[std::size_t(i) * a_row]);
      const FloatBatch a1(depth == 2 ? a[std::size_t(i) * a_row + a_col] : 0.0f);
      const float* b1 = depth == 2 ? b + ldb : b;
      int j = 0;
      for (; j + V <= n; j += V) {
        const FloatBatch old = accumulate ? FloatBatch::load_unaligned(ci + j) : FloatBatch(0.0f);
        FloatBatch v = xsimd::fma(a0, FloatBatch::load_unaligned(b + j), old);
        if (depth == 2) {
          v = xsimd::fma(a1, FloatBatch::load_unaligned(b1 + j), v);
        }
        v.store_unaligned(ci + j);
      }
      const float s0 = a[std::size_t(i) * a_row];
      const float s1 = depth == 2 ? a[std::size_t(i) * a_row + a_col] : 0.0f;
      for (; j < n; ++j) {
        const float old = accumulate ? ci[j] : 0.0f;
        ci[j] = old + (depth == 2 ? s0 * b[j] + s1 * b1[j] : s0 * b[j]);
      }
    }
    return;
  }
  if (m == 1) {
    // One row of C (a batch-1 input gradient, bound by reading B once): stream B's rows in
    // order, four at a time into the row of C, which stays in L1.
    int k = 0;
    for (; k + 4 <= depth; k += 4) {
      const float* b0 = b + std::size_t(k) * ldb;
      const float* b1 = b0 + ldb;
      const float* b2 = b1 + ldb;
      const float* b3 = b2 + ldb;
      const float s0 = a[std::size_t(k) * a_col], s1 = a[std::size_t(k + 1) * a_col];
      const float s2 = a[std::size_t(k + 2) * a_col], s3 = a[std::size_t(k + 3) * a_col];
      const FloatBatch a0(s0), a1(s1), a2(s2), a3(s3);
      int j = 0;
      for (; j + V <= n; j += V) {
        FloatBatch v =
            xsimd::fma(a0, FloatBatch::load_unaligned(b0 + j), FloatBatch::load_unaligned(c + j));
        v = xsimd::fma(a1, FloatBatch::load_unaligned(b1 + j), v);
        v = xsimd::fma(a2, FloatBatch::load_unaligned(b2 + j), v);
        xsimd::fma(a3, FloatBatch::load_unaligned(b3 + j), v).store_unaligned(c + j);
      }
      for (; j < n; ++j) {
        c[j] += s0 * b0[j] + s1 * b1[j] + s2 * b2[j] + s3 * b3[j];
      }
    }
    for (; k < depth; ++k) {
      const float* bk = b + std::size_t(k) * ldb;
      const float sk = a[std::size_t(k) * a_col];
      const FloatBatch ak(sk);
      int j = 0;
      for (; j + V <= n; j += V) {
        xsimd::fma(ak, FloatBatch::load_unaligned(bk + j), FloatBatch::load_unaligned(c + j))
            .store_unaligned(c + j);
      }
      for (; j < n; ++j) {
        c[j] += sk * bk[j];
      }
    }
    return;
  }
  const int full = n / V;  // whole vectors of columns
  const int tail = n - full * V;
  if (tail > 0) {
    const int j0 = full * V;
    for (int k = 0; k < depth; ++k) {
      const float* src = b + std::size_t(k) * ldb + j0;
      float* dst = scratch + std::size_t(k) * V;
      for (int l = 0; l < V; ++l) {
        dst[l] = l < tail ? src[l] : 0.0f;
      }
    }
  }
  // Column panels of B, each with every row block of C; the tail from the packed copy.
  auto panels = [&](int r0, int rows) {
    const float* ar = a + std::size_t(r0) * a_row;
    float* cr = c + std::size_t(r0) * ldc;
    int v0 = 0;
    for (; v0 + kNr <= full; v0 += kNr) {
      column_panel<kNr>(rows, depth, ar, a_row, a_col, b + v0 * V, ldb, cr + v0 * V, ldc, kNr * V,
                        accumulate);
    }
    for (; v0 < full; ++v0) {
      column_panel<1>(rows, depth, ar, a_row, a_col, b + v0 * V, ldb, cr + v0 * V, ldc, V,
                      accumulate);
    }
    if (tail > 0) {
      column_panel<1>(rows, depth, ar, a_row, a_col, scratch, std::size_t(V), cr + full * V, ldc,
                      tail, accumulate);
    }
  };
  // A shallow product (a per-step weight gradient: depth = the batch) is bound by the traffic
  // of C: sweep C in row blocks, each row streamed once. A deep one re-reads B for every row
  // block: sweep column panels, whose rows of B stay in cache.
  if (std::size_t(depth) * std::size_t(n) * sizeof(float) <= (std::size_t(128) << 10)) {
    for (int r0 = 0; r0 < m; r0 += kMr) {
      panels(r0, m - r0 < kMr ? m - r0 : kMr);
    }
  } else {
    panels(0, m);
  }
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_avx2)
  if (!accumulate) {
    _mm_sfence();  // the streaming stores are weakly ordered: complete them before returning
  }
#endif
}

}  // namespace dvs::engine::kernels
