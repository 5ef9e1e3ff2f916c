// Compiled once per instruction set by dvs_add_simd_kernels. Everything here is either an
// explicit specialization for this level or has internal linkage (see arch.hpp).
// The sparse backward of the fused conv + ReLU + max-pool: per output channel, the winners'
// 3x3 neighbourhoods, from the planar image or from a channels-last copy of a pooled row's rows.
#include "dvs/engine/simd/arch.hpp"
#include "kernels.hpp"

namespace dvs::engine::kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
}  // namespace

namespace {
// The 3-tap rows of the sparse backward are rows of 4: one 128-bit vector at every level.
#if defined(DVS_SIMD_ARCH_neon64)
using Quad = xsimd::batch<float, xsimd::neon64>;
#else
using Quad = xsimd::batch<float, xsimd::sse2>;
#endif
static_assert(Quad::size == 4);
}  // namespace

namespace {
// CI input channels at once: 3 * CI row accumulators stay in registers across the winners, and
// each winner's gradient is broadcast once for all of them.
template <int CI>
void sparse_weight_grad_channels(std::size_t plane, int cps, const float* xp,
                                 const std::uint32_t* at, const float* g, int count, float* acc) {
  const std::size_t r1 = std::size_t(cps), r2 = 2 * std::size_t(cps);
  Quad a[CI][3];
  for (int c = 0; c < CI; ++c) {
    for (int r = 0; r < 3; ++r) {
      a[c][r] = Quad(0.0f);
    }
  }
  for (int i = 0; i < count; ++i) {
    const float* p = xp + at[i];
    const Quad gv(g[i]);
    for (int c = 0; c < CI; ++c) {
      const float* q = p + c * plane;
      a[c][0] = xsimd::fma(gv, Quad::load_unaligned(q), a[c][0]);
      a[c][1] = xsimd::fma(gv, Quad::load_unaligned(q + r1), a[c][1]);
      a[c][2] = xsimd::fma(gv, Quad::load_unaligned(q + r2), a[c][2]);
    }
  }
  for (int c = 0; c < CI; ++c) {
    for (int r = 0; r < 3; ++r) {
      float* out = acc + c * 12 + r * 4;
      (Quad::load_unaligned(out) + a[c][r]).store_unaligned(out);
    }
  }
}

// Channels per pass: 12 accumulators where there are 32 registers, else 6 (of 16).
#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_neon64)
constexpr int kSparseChannels = 4;
#else
constexpr int kSparseChannels = 2;
#endif
}  // namespace

template <>
void Conv<kLevel>::sparse_weight_grad(int cin, std::size_t plane, int cps, const float* xp,
                                      const std::uint32_t* at, const float* g, int count,
                                      float* acc) {
  int ci = 0;
  for (; ci + kSparseChannels <= cin; ci += kSparseChannels) {
    sparse_weight_grad_channels<kSparseChannels>(plane, cps, xp + ci * plane, at, g, count,
                                                 acc + ci * 12);
  }
  for (; ci < cin; ++ci) {
    sparse_weight_grad_channels<1>(plane, cps, xp + ci * plane, at, g, count, acc + ci * 12);
  }
}

template <>
void Conv<kLevel>::pack_rows_channels_last4(const float* x, int h, int w, int r0, int rows,
                                            float* dst) {
  const std::size_t plane = std::size_t(h) * w;
  for (int r = 0; r < rows; ++r) {
    const std::size_t src_row = std::size_t(r0 + r) * w;
    float* out = dst + std::size_t(r) * w * 4;
    int col = 0;
#if defined(DVS_SIMD_ARCH_avx512)
    // 16 columns of the 4 channels: a 4x4 transpose inside each 128-bit lane gives column
    // 4L + j of lane L in u_j, then the lanes are regrouped so that vector q holds columns
    // 4q .. 4q + 3.
    for (; col + 16 <= w; col += 16) {
      const __m512 a0 = _mm512_loadu_ps(x + src_row + col);
      const __m512 a1 = _mm512_loadu_ps(x + plane + src_row + col);
      const __m512 a2 = _mm512_loadu_ps(x + 2 * plane + src_row + col);
      const __m512 a3 = _mm512_loadu_ps(x + 3 * plane + src_row + col);
      const __m512 t0 = _mm512_unpacklo_ps(a0, a1), t1 = _mm512_unpackhi_ps(a0, a1);
      const __m512 t2 = _mm512_unpacklo_ps(a2, a3), t3 = _mm512_unpackhi_ps(a2, a3);
      const __m512d t0d = _mm512_castps_pd(t0), t1d = _mm512_castps_pd(t1);
      const __m512d t2d = _mm512_castps_pd(t2), t3d = _mm512_castps_pd(t3);
      const __m512 u0 = _mm512_castpd_ps(_mm512_unpacklo_pd(t0d, t2d));
      const __m512 u1 = _mm512_castpd_ps(_mm512_unpackhi_pd(t0d, t2d));
      const __m512 u2 = _mm512_castpd_ps(_mm512_unpacklo_pd(t1d, t3d));
      const __m512 u3 = _mm512_castpd_ps(_mm512_unpackhi_pd(t1d, t3d));
      const __m512 v0 = _mm512_shuffle_f32x4(u0, u1, 0x44), v1 = _mm512_shuffle_f32x4(u0, u1, 0xEE);
      const __m512 v2 = _mm512_shuffle_f32x4(u2, u3, 0x44), v3 = _mm512_shuffle_f32x4(u2, u3, 0xEE);
      float* o = out + std::size_t(col) * 4;
      _mm512_storeu_ps(o, _mm512_shuffle_f32x4(v0, v2, 0x88));
      _mm512_storeu_ps(o + 16, _mm512_shuffle_f32x4(v0, v2, 0xDD));
      _mm512_storeu_ps(o + 32, _mm512_shuffle_f32x4(v1, v3, 0x88));
      _mm512_storeu_ps(o + 48, _mm512_shuffle_f32x4(v1, v3, 0xDD));
    }
#endif
    for (; col < w; ++col) {
      for (int ci = 0; ci < 4; ++ci) {
        out[std::size_t(col) * 4 + ci] = x[ci * plane + src_row + col];
      }
    }
  }
}

namespace {
// sparse_weight_grad from a channels-last copy of C channels: lane j * C + ci of the 4 * C floats
// of a neighbourhood row is column j of channel ci.
template <int C>
void sparse_weight_grad_channels_last(const float* xcl, int w, std::uint32_t base,
                                      const std::uint32_t* at, const float* g, int count,
                                      float* acc) {
  constexpr int kRow = 4 * C;
  constexpr int kParts = kRow / V;
  static_assert(kParts * V == kRow);
  const std::size_t r1 = std::size_t(w) * C, r2 = 2 * r1;
  FloatBatch a[3][kParts];
  for (int r = 0; r < 3; ++r) {
    for (int q = 0; q < kParts; ++q) {
      a[r][q] = FloatBatch(0.0f);
    }
  }
  for (int i = 0; i < count; ++i) {
    const float* p = xcl + std::size_t(at[i] - base) * C;
    const FloatBatch gv(g[i]);
    for (int q = 0; q < kParts; ++q) {
      a[0][q] = xsimd::fma(gv, FloatBatch::load_unaligned(p + q * V), a[0][q]);
      a[1][q] = xsimd::fma(gv, FloatBatch::load_unaligned(p + r1 + q * V), a[1][q]);
      a[2][q] = xsimd::fma(gv, FloatBatch::load_unaligned(p + r2 + q * V), a[2][q]);
    }
  }
  alignas(64) float lanes[kRow];
  for (int r = 0; r < 3; ++r) {
    for (int q = 0; q < kParts; ++q) {
      a[r][q].store_aligned(lanes + q * V);
    }
    for (int j = 0; j < 4; ++j) {
      for (int ci = 0; ci < C; ++ci) {
        acc[ci * 12 + r * 4 + j] += lanes[j * C + ci];
      }
    }
  }
}
}  // namespace

template <>
void Conv<kLevel>::sparse_weight_grad_cl4(const float* xcl, int w, std::uint32_t base,
                                          const std::uint32_t* at, const float* g, int count,
                                          float* acc) {
  sparse_weight_grad_channels_last<4>(xcl, w, base, at, g, count, acc);
}

template <>
void Conv<kLevel>::sparse_input_grad(int cin, std::size_t plane, int cps, float* dx,
                                     const std::uint32_t* at, const float* g, int count,
                                     const float* wrows) {
  for (int i = 0; i < count; ++i) {
    const Quad gv(g[i]);
    for (int ci = 0; ci < cin; ++ci) {
      float* q = dx + ci * plane + at[i];
      const float* w = wrows + ci * 12;
      for (int ky = 0; ky < 3; ++ky) {
        float* row = q + std::size_t(ky) * cps;
        xsimd::fma(gv, Quad::load_unaligned(w + 4 * ky), Quad::load_unaligned(row))
            .store_unaligned(row);
      }
    }
  }
}

namespace {
#if defined(DVS_SIMD_ARCH_avx512)
// r[i] = row i of an 8x8 block; on return r[j] = column j (r[j][i] = old r[i][j]).
inline void transpose8x8(__m256 r[8]) {
  __m256 t[8], u[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  // u[4h + j] holds column j (lower 128 bits) and j + 4 (upper) of rows 4h .. 4h + 3.
  for (int half = 0; half < 2; ++half) {
    const __m256* th = t + 4 * half;
    u[4 * half + 0] = _mm256_shuffle_ps(th[0], th[2], 0x44);
    u[4 * half + 1] = _mm256_shuffle_ps(th[0], th[2], 0xEE);
    u[4 * half + 2] = _mm256_shuffle_ps(th[1], th[3], 0x44);
    u[4 * half + 3] = _mm256_shuffle_ps(th[1], th[3], 0xEE);
  }
  for (int j = 0; j < 4; ++j) {
    r[j] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x20);
    r[j + 4] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x31);
  }
}
#endif
}  // namespace

template <>
void Conv<kLevel>::pack_rows_channels_last8(const float* x, int h, int w, int r0, int rows,
                                            float* dst) {
  const std::size_t plane = std::size_t(h) * w;
  for (int r = 0; r < rows; ++r) {
    const std::size_t src_row = std::size_t(r0 + r) * w;
    float* out = dst + std::size_t(r) * w * 8;
    int col = 0;
#if defined(DVS_SIMD_ARCH_avx512)
    for (; col + 8 <= w; col += 8) {
      __m256 b[8];
      for (int ci = 0; ci < 8; ++ci) {
        b[ci] = _mm256_loadu_ps(x + ci * plane + src_row + col);
      }
      transpose8x8(b);
      for (int j = 0; j < 8; ++j) {
        _mm256_storeu_ps(out + std::size_t(col + j) * 8, b[j]);
      }
    }
#endif
    for (; col < w; ++col) {
      for (int ci = 0; ci < 8; ++ci) {
        out[std::size_t(col) * 8 + ci] = x[ci * plane + src_row + col];
      }
    }
  }
}

template <>
void Conv<kLevel>::unpack_add_rows_channels_last8(const float* src, int h, int w, int r0, int rows,
                                                  float* x) {
  const std::size_t plane = std::size_t(h) * w;
  for (int r = 0; r < rows; ++r) {
    const std::size_t dst_row = std::size_t(r0 + r) * w;
    const float* in = src + std::size_t(r) * w * 8;
    int col = 0;
#if defined(DVS_SIMD_ARCH_avx512)
    for (; col + 8 <= w; col += 8) {
      __m256 b[8];
      for (int j = 0; j < 8; ++j) {
        b[j] = _mm256_loadu_ps(in + std::size_t(col + j) * 8);
      }
      transpose8x8(b);
      for (int ci = 0; ci < 8; ++ci) {
        float* o = x + ci * plane + dst_row + col;
        _mm256_storeu_ps(o, _mm256_add_ps(_mm256_loadu_ps(o), b[ci]));
      }
    }
#endif
    for (; col < w; ++col) {
      for (int ci = 0; ci < 8; ++ci) {
        x[ci * plane + dst_row + col] += in[std::size_t(col) * 8 + ci];
      }
    }
  }
}

template <>
void Conv<kLevel>::sparse_weight_grad_cl8(const float* xcl, int w, std::uint32_t base,
                                          const std::uint32_t* at, const float* g, int count,
                                          float* acc) {
  sparse_weight_grad_channels_last<8>(xcl, w, base, at, g, count, acc);
}

template <>
void Conv<kLevel>::sparse_input_grad_cl8(float* dxcl, int w, std::uint32_t base,
                                         const std::uint32_t* at, const float* g, int count,
                                         const float* wcl) {
  constexpr int kParts = 32 / V;
  const std::size_t stride = std::size_t(w) * 8;
  FloatBatch wv[3][kParts];
  for (int r = 0; r < 3; ++r) {
    for (int q = 0; q < kParts; ++q) {
      wv[r][q] = FloatBatch::load_unaligned(wcl + r * 32 + q * V);
    }
  }
  for (int i = 0; i < count; ++i) {
    float* p = dxcl + std::size_t(at[i] - base) * 8;
    const FloatBatch gv(g[i]);
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < kParts; ++q) {
        float* o = p + r * stride + q * V;
        xsimd::fma(gv, wv[r][q], FloatBatch::load_unaligned(o)).store_unaligned(o);
      }
    }
  }
}

template <>
int Conv<kLevel>::winner_list(const float* y, const float* dy, const std::uint8_t* argmax, int lo,
                              int hi, int k, std::uint32_t corner, const std::int32_t* wo,
                              std::uint32_t* at, float* g, float* bsum) {
  int count = 0;
  int ox = lo;
#if defined(DVS_SIMD_ARCH_avx512)
  if (k == 4) {
    // 16 windows at once: the live ones' offsets and gradients compressed into the lists
    // (whole vectors stored, the list has the slack), the argmax table in one register.
    const __m512i table = _mm512_loadu_si512(wo);
    const __m512i step =
        _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60);
    const __m512 zero = _mm512_setzero_ps();
    __m512 sum = zero;
    for (; ox < hi; ox += 16) {
      const __mmask16 in =
          hi - ox >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << unsigned(hi - ox)) - 1u);
      const __m512 yv = _mm512_maskz_loadu_ps(in, y + ox);
      const __m512 gv = _mm512_maskz_loadu_ps(in, dy + ox);
      const __m512i a = _mm512_cvtepu8_epi32(_mm_maskz_loadu_epi8(in, argmax + ox));
      // y > 0 (false for NaN) and dy != 0 (true for NaN), as the scalar test.
      const __mmask16 live = _mm512_mask_cmp_ps_mask(in, yv, zero, _CMP_GT_OQ) &
                             _mm512_mask_cmp_ps_mask(in, gv, zero, _CMP_NEQ_UQ);
      const __m512i off =
          _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(corner + std::uint32_t(ox) * 4u)),
                           _mm512_add_epi32(step, _mm512_permutexvar_epi32(a, table)));
      _mm512_storeu_si512(at + count, _mm512_maskz_compress_epi32(live, off));
      _mm512_storeu_ps(g + count, _mm512_maskz_compress_ps(live, gv));
      sum = _mm512_mask_add_ps(sum, live, sum, gv);
      count += __builtin_popcount(unsigned(live));
    }
    *bsum += _mm512_reduce_add_ps(sum);
    return count;
  }
#endif
  float sum = 0.0f;
  for (; ox < hi; ++ox) {  // branch-free: a dead window is written, not kept
    const float gv = dy[ox];
    const bool live = y[ox] > 0.0f && gv != 0.0f;
    at[count] = corner + static_cast<std::uint32_t>(ox * k + wo[argmax[ox]]);
    g[count] = gv;
    count += live ? 1 : 0;
    sum += live ? gv : 0.0f;
  }
  *bsum += sum;
  return count;
}

}  // namespace dvs::engine::kernels
