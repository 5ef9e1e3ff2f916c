// Compiled once per instruction set by dvs_add_simd_kernels (see dvs/engine/simd/arch.hpp for the
// rules), with -ffp-contract=off so the coordinates round as the reference's do.
//
// Sampling is integer work on gathered or permuted taps, which xsimd 8 has no form for (no
// byte-scaled gather, no word permute, no narrowing store), so the x86 levels use intrinsics for
// it; every lane that a fast path cannot take goes through the reference's own per-pixel code.
#include "dvs/engine/simd/arch.hpp"
#include "warp_kernels.hpp"
#include "warp_pixel.hpp"

#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_avx2)
#include <immintrin.h>
#endif

namespace dvs::video::warp_kernels {
namespace {
using namespace dvs::simd::this_arch;
constexpr int V = static_cast<int>(kFloatLanes);
constexpr int F = kFracBits;

template <class Sample>
void sample_scalar(const SourcePlane& p, const float* sx, const float* sy, int k0, int k1,
                   Sample* out) {
  for (int k = k0; k < k1; ++k) {
    out[k] = sample_pixel<Sample>(p, sx[k], sy[k]);
  }
}

#if defined(DVS_SIMD_ARCH_avx512) || defined(DVS_SIMD_ARCH_avx2)
// dvs_run's sources come cold from memory (decoded frames wait for their look-ahead), and each
// output row starts a new source row that the hardware prefetcher only picks up after several
// misses: BM_RenderI420Sources took 3.7 ms per 1080p frame from 16 cycled sources against 2.1 ms
// from one. Asking for the row that an output row about six rows further down will start on,
// a little ahead along it, brings that to the one-source time.
constexpr int kPrefetchRowsBelow = 6;
constexpr int kPrefetchBytesAhead = 128;
// A prefetch never faults, so the address may lie past the plane; it is formed as an integer
// because a pointer out there would be undefined behaviour.
void prefetch_rows_below(const std::uint8_t* row, std::ptrdiff_t stride) {
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(row) +
                            static_cast<std::uintptr_t>(kPrefetchRowsBelow * stride) +
                            kPrefetchBytesAhead;
  _mm_prefetch(reinterpret_cast<const char*>(at), _MM_HINT_T0);
}
#endif

#if defined(DVS_SIMD_ARCH_avx512)
// A byte gather's lanes hold the two taps in bytes 0 and 1: move them to words 0 and 1.
__m512i byte_taps_to_words(__m512i g) {
  const __m512i byte = _mm512_set1_epi32(0xff);
  return _mm512_or_si512(_mm512_and_si512(g, byte),
                         _mm512_slli_epi32(_mm512_and_si512(_mm512_srli_epi32(g, 8), byte), 16));
}

// The bilinear blend of warp_pixel.hpp on 16 lanes: `top` and `bottom` hold each pixel's left
// tap in the low word and its right tap in the high word.
__m512i blend_taps(__m512i top, __m512i bottom, __m512i fx, __m512i fy) {
  const __m512i low_word = _mm512_set1_epi32(0xffff);
  const __m512i p00 = _mm512_and_si512(top, low_word), p01 = _mm512_srli_epi32(top, 16);
  const __m512i p10 = _mm512_and_si512(bottom, low_word), p11 = _mm512_srli_epi32(bottom, 16);
  const __m512i t = _mm512_add_epi32(_mm512_slli_epi32(p00, F),
                                     _mm512_mullo_epi32(_mm512_sub_epi32(p01, p00), fx));
  const __m512i b = _mm512_add_epi32(_mm512_slli_epi32(p10, F),
                                     _mm512_mullo_epi32(_mm512_sub_epi32(p11, p10), fx));
  return _mm512_srai_epi32(
      _mm512_add_epi32(
          _mm512_add_epi32(_mm512_slli_epi32(t, F), _mm512_mullo_epi32(_mm512_sub_epi32(b, t), fy)),
          _mm512_set1_epi32(1 << (2 * F - 1))),
      2 * F);
}

// The smaller of lanes 0 and 15. Along an output row the coordinates are monotonic within a
// mesh cell, so this is usually the lanes' minimum; where it is not, some lane lies below the
// window, the window test fails and the gathers run instead, so the result is exact either way.
int end_lanes_min(__m512i v) {
  const int first = _mm_cvtsi128_si32(_mm512_castsi512_si128(v));
  const int last = _mm_extract_epi32(_mm512_extracti32x4_epi32(v, 3), 3);
  return first < last ? first : last;
}

// The same blend for 8-bit taps, where every intermediate fits a signed word: each multiply-add
// pair gives p0 * (2^F - f) + p1 * f = p0 * 2^F + (p1 - p0) * f, the reference's sum exactly.
__m512i blend_byte_taps(__m512i top, __m512i bottom, __m512i fx, __m512i fy) {
  const __m512i full = _mm512_set1_epi32(1 << F);
  const __m512i wx = _mm512_or_si512(_mm512_sub_epi32(full, fx), _mm512_slli_epi32(fx, 16));
  const __m512i wy = _mm512_or_si512(_mm512_sub_epi32(full, fy), _mm512_slli_epi32(fy, 16));
  const __m512i t = _mm512_madd_epi16(top, wx);
  const __m512i b = _mm512_madd_epi16(bottom, wx);
  const __m512i v = _mm512_madd_epi16(_mm512_or_si512(t, _mm512_slli_epi32(b, 16)), wy);
  return _mm512_srai_epi32(_mm512_add_epi32(v, _mm512_set1_epi32(1 << (2 * F - 1))), 2 * F);
}

// 16 lanes. Fast path: the 16 taps' rows span at most two neighbouring rows and their columns
// fit in one 32-sample window, so three row loads and word permutes replace the gathers.
// Next: gathers (any position at least one window from the right and bottom edge). Else scalar.
template <class Sample>
void sample_avx512(const SourcePlane& p, const float* sx, const float* sy, int n, Sample* out) {
  constexpr int kSize = static_cast<int>(sizeof(Sample));
  const __m512 scale = _mm512_set1_ps(static_cast<float>(1 << F));
  const __m512i frac_mask = _mm512_set1_epi32((1 << F) - 1);
  const __m512i stride = _mm512_set1_epi32(static_cast<int>(p.stride));
  const __m512i window_span = _mm512_set1_epi32(30);
  const __m512i one = _mm512_set1_epi32(1);
  // A gather reads 4 bytes: two 16-bit samples, or four 8-bit ones.
  const __m512i gather_x_max = _mm512_set1_epi32(p.width - 4 / kSize);
  const __m512i gather_y_max = _mm512_set1_epi32(p.height - 2);
  // The unsigned range tests below need non-negative bounds, the gather offsets int32.
  const bool can_gather = p.width >= 4 / kSize && p.height >= 2 &&
                          p.stride * static_cast<std::ptrdiff_t>(p.height) < (1LL << 31);
  int k = 0;
  for (; k + 16 <= n; k += 16) {
    const __m512i xf = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(sx + k), scale));
    const __m512i yf = _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(sy + k), scale));
    const __m512i ix = _mm512_srai_epi32(xf, F);
    const __m512i iy = _mm512_srai_epi32(yf, F);
    const __m512i fx = _mm512_and_si512(xf, frac_mask);
    const __m512i fy = _mm512_and_si512(yf, frac_mask);
    __m512i top, bottom;
    const int x0 = end_lanes_min(ix);
    const int y0 = end_lanes_min(iy);
    const __m512i dx = _mm512_sub_epi32(ix, _mm512_set1_epi32(x0));
    const __m512i dy = _mm512_sub_epi32(iy, _mm512_set1_epi32(y0));
    const bool windowed = x0 >= 0 && x0 <= p.width - 32 && y0 >= 0 && y0 <= p.height - 3 &&
                          _mm512_cmpgt_epu32_mask(dx, window_span) == 0 &&
                          _mm512_cmpgt_epu32_mask(dy, one) == 0;
    if (windowed) {
      const std::uint8_t* row = p.data + y0 * p.stride + static_cast<std::ptrdiff_t>(x0) * kSize;
      prefetch_rows_below(row, p.stride);
      __m512i r0, r1, r2;
      if constexpr (kSize == 1) {
        r0 = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row)));
        r1 = _mm512_cvtepu8_epi16(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + p.stride)));
        r2 = _mm512_cvtepu8_epi16(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 2 * p.stride)));
      } else {
        r0 = _mm512_loadu_si512(row);
        r1 = _mm512_loadu_si512(row + p.stride);
        r2 = _mm512_loadu_si512(row + 2 * p.stride);
      }
      // Each 32-bit lane takes words dx and dx + 1 of the window: its left and right tap.
      const __m512i pick = _mm512_or_si512(dx, _mm512_slli_epi32(_mm512_add_epi32(dx, one), 16));
      const __m512i t0 = _mm512_permutexvar_epi16(pick, r0);
      const __m512i t1 = _mm512_permutexvar_epi16(pick, r1);
      const __m512i t2 = _mm512_permutexvar_epi16(pick, r2);
      const __mmask16 lower = _mm512_cmpeq_epi32_mask(dy, one);
      top = _mm512_mask_blend_epi32(lower, t0, t1);
      bottom = _mm512_mask_blend_epi32(lower, t1, t2);
    } else {
      const __mmask16 inside =
          _mm512_cmple_epu32_mask(ix, gather_x_max) & _mm512_cmple_epu32_mask(iy, gather_y_max);
      if (inside != 0xffff || !can_gather) {
        sample_scalar(p, sx, sy, k, k + 16, out);
        continue;
      }
      const __m512i off =
          _mm512_add_epi32(_mm512_mullo_epi32(iy, stride), _mm512_slli_epi32(ix, kSize - 1));
      top = _mm512_i32gather_epi32(off, p.data, 1);
      bottom = _mm512_i32gather_epi32(_mm512_add_epi32(off, stride), p.data, 1);
      if constexpr (kSize == 1) {
        top = byte_taps_to_words(top);
        bottom = byte_taps_to_words(bottom);
      }
    }
    __m512i v;
    if constexpr (kSize == 1) {
      v = blend_byte_taps(top, bottom, fx, fy);
    } else {
      v = blend_taps(top, bottom, fx, fy);
    }
    if constexpr (kSize == 1) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm512_cvtepi32_epi8(v));
    } else {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), _mm512_cvtepi32_epi16(v));
    }
  }
  sample_scalar(p, sx, sy, k, n, out);
}
#endif

#if defined(DVS_SIMD_ARCH_avx2)
// A byte gather's lanes hold the two taps in bytes 0 and 1: move them to words 0 and 1.
__m256i byte_taps_to_words(__m256i g) {
  const __m256i byte = _mm256_set1_epi32(0xff);
  return _mm256_or_si256(_mm256_and_si256(g, byte),
                         _mm256_slli_epi32(_mm256_and_si256(_mm256_srli_epi32(g, 8), byte), 16));
}

// The bilinear blend of warp_pixel.hpp on 8 lanes: `top` and `bottom` hold each pixel's left
// tap in the low word and its right tap in the high word.
__m256i blend_taps(__m256i top, __m256i bottom, __m256i fx, __m256i fy) {
  const __m256i low_word = _mm256_set1_epi32(0xffff);
  const __m256i p00 = _mm256_and_si256(top, low_word), p01 = _mm256_srli_epi32(top, 16);
  const __m256i p10 = _mm256_and_si256(bottom, low_word), p11 = _mm256_srli_epi32(bottom, 16);
  const __m256i t = _mm256_add_epi32(_mm256_slli_epi32(p00, F),
                                     _mm256_mullo_epi32(_mm256_sub_epi32(p01, p00), fx));
  const __m256i b = _mm256_add_epi32(_mm256_slli_epi32(p10, F),
                                     _mm256_mullo_epi32(_mm256_sub_epi32(p11, p10), fx));
  return _mm256_srai_epi32(
      _mm256_add_epi32(
          _mm256_add_epi32(_mm256_slli_epi32(t, F), _mm256_mullo_epi32(_mm256_sub_epi32(b, t), fy)),
          _mm256_set1_epi32(1 << (2 * F - 1))),
      2 * F);
}

// The 8-bit blend through word multiply-adds, as blend_byte_taps at AVX-512 explains.
__m256i blend_byte_taps(__m256i top, __m256i bottom, __m256i fx, __m256i fy) {
  const __m256i full = _mm256_set1_epi32(1 << F);
  const __m256i wx = _mm256_or_si256(_mm256_sub_epi32(full, fx), _mm256_slli_epi32(fx, 16));
  const __m256i wy = _mm256_or_si256(_mm256_sub_epi32(full, fy), _mm256_slli_epi32(fy, 16));
  const __m256i t = _mm256_madd_epi16(top, wx);
  const __m256i b = _mm256_madd_epi16(bottom, wx);
  const __m256i v = _mm256_madd_epi16(_mm256_or_si256(t, _mm256_slli_epi32(b, 16)), wy);
  return _mm256_srai_epi32(_mm256_add_epi32(v, _mm256_set1_epi32(1 << (2 * F - 1))), 2 * F);
}

// The smaller of lanes 0 and 7: end_lanes_min at AVX-512 says why that is enough.
int end_lanes_min(__m256i v) {
  const int first = _mm_cvtsi128_si32(_mm256_castsi256_si128(v));
  const int last = _mm256_extract_epi32(v, 7);
  return first < last ? first : last;
}

// Samples x0 .. x0 + 7 of a row as 32-bit lanes, each holding sample i (low word) and sample
// i + 1 (high word): one lane permute then picks both taps of a pixel.
template <class Sample>
__m256i tap_pairs(const std::uint8_t* row) {
  if constexpr (sizeof(Sample) == 1) {
    const __m256i a = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row)));
    const __m256i b =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + 1)));
    return _mm256_or_si256(a, _mm256_slli_epi32(b, 16));
  } else {
    const __m256i a = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row)));
    const __m256i b =
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 2)));
    return _mm256_or_si256(a, _mm256_slli_epi32(b, 16));
  }
}

// 8 lanes. Fast path: the taps' rows span at most two neighbouring rows and their columns 9
// samples (a crop's zoom keeps a source step near or below one pixel), so three rows of tap
// pairs and lane permutes replace the gathers. Next: gathers where every tap is inside the
// plane. Else scalar.
template <class Sample>
void sample_avx2(const SourcePlane& p, const float* sx, const float* sy, int n, Sample* out) {
  constexpr int kSize = static_cast<int>(sizeof(Sample));
  const __m256 scale = _mm256_set1_ps(static_cast<float>(1 << F));
  const __m256i frac_mask = _mm256_set1_epi32((1 << F) - 1);
  const __m256i stride = _mm256_set1_epi32(static_cast<int>(p.stride));
  const __m256i x_max = _mm256_set1_epi32(p.width - 4 / kSize);
  const __m256i y_max = _mm256_set1_epi32(p.height - 2);
  const __m256i window_span = _mm256_set1_epi32(7);
  const __m256i one = _mm256_set1_epi32(1);
  // The unsigned range tests below need non-negative bounds, the gather offsets int32.
  const bool can_gather = p.width >= 4 / kSize && p.height >= 2 &&
                          p.stride * static_cast<std::ptrdiff_t>(p.height) < (1LL << 31);
  const int* base = reinterpret_cast<const int*>(p.data);
  // Unsigned a <= m  <=>  max(a, m) == m: negative values fail as well.
  const auto all_at_most = [](__m256i a, __m256i m) {
    return _mm256_movemask_epi8(_mm256_cmpeq_epi32(_mm256_max_epu32(a, m), m)) == -1;
  };
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256i xf = _mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(sx + k), scale));
    const __m256i yf = _mm256_cvtps_epi32(_mm256_mul_ps(_mm256_loadu_ps(sy + k), scale));
    const __m256i ix = _mm256_srai_epi32(xf, F);
    const __m256i iy = _mm256_srai_epi32(yf, F);
    const int x0 = end_lanes_min(ix);
    const int y0 = end_lanes_min(iy);
    const __m256i dx = _mm256_sub_epi32(ix, _mm256_set1_epi32(x0));
    const __m256i dy = _mm256_sub_epi32(iy, _mm256_set1_epi32(y0));
    __m256i top, bottom;
    if (x0 >= 0 && x0 <= p.width - 9 && y0 >= 0 && y0 <= p.height - 3 &&
        all_at_most(dx, window_span) && all_at_most(dy, one)) {
      const std::uint8_t* row = p.data + y0 * p.stride + static_cast<std::ptrdiff_t>(x0) * kSize;
      prefetch_rows_below(row, p.stride);
      const __m256i t0 = _mm256_permutevar8x32_epi32(tap_pairs<Sample>(row), dx);
      const __m256i t1 = _mm256_permutevar8x32_epi32(tap_pairs<Sample>(row + p.stride), dx);
      const __m256i t2 = _mm256_permutevar8x32_epi32(tap_pairs<Sample>(row + 2 * p.stride), dx);
      const __m256i lower = _mm256_cmpeq_epi32(dy, one);
      top = _mm256_blendv_epi8(t0, t1, lower);
      bottom = _mm256_blendv_epi8(t1, t2, lower);
    } else {
      if (!can_gather || !all_at_most(ix, x_max) || !all_at_most(iy, y_max)) {
        sample_scalar(p, sx, sy, k, k + 8, out);
        continue;
      }
      const __m256i off =
          _mm256_add_epi32(_mm256_mullo_epi32(iy, stride), _mm256_slli_epi32(ix, kSize - 1));
      top = _mm256_i32gather_epi32(base, off, 1);
      bottom = _mm256_i32gather_epi32(base, _mm256_add_epi32(off, stride), 1);
      if constexpr (kSize == 1) {
        top = byte_taps_to_words(top);
        bottom = byte_taps_to_words(bottom);
      }
    }
    const __m256i fx = _mm256_and_si256(xf, frac_mask);
    const __m256i fy = _mm256_and_si256(yf, frac_mask);
    __m256i v;
    if constexpr (kSize == 1) {
      v = blend_byte_taps(top, bottom, fx, fy);
    } else {
      v = blend_taps(top, bottom, fx, fy);
    }
    // Narrow the 8 lanes (each within the sample's range) in order.
    const __m256i words = _mm256_permute4x64_epi64(_mm256_packus_epi32(v, v), 0x08);
    if constexpr (kSize == 1) {
      const __m128i bytes = _mm_packus_epi16(_mm256_castsi256_si128(words), _mm_setzero_si128());
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + k), bytes);
    } else {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm256_castsi256_si128(words));
    }
  }
  sample_scalar(p, sx, sy, k, n, out);
}
#endif

template <class Sample>
void sample(const SourcePlane& p, const float* sx, const float* sy, int n, Sample* out) {
#if defined(DVS_SIMD_ARCH_avx512)
  sample_avx512(p, sx, sy, n, out);
#elif defined(DVS_SIMD_ARCH_avx2)
  sample_avx2(p, sx, sy, n, out);
#else
  // SSE2 and NEON have no gather: the per-pixel code (what the reference runs).
  sample_scalar(p, sx, sy, 0, n, out);
#endif
}

}  // namespace

template <>
void Warp<kLevel>::row_coords(const RowGeometry& g, float* sx, float* sy) {
  for (int c = 0; c < g.cells; ++c) {
    const int x1 = g.cell_begin[c + 1];
    const FloatBatch vx(g.vx[c]), dx(g.vx[c + 1] - g.vx[c]);
    const FloatBatch vy(g.vy[c]), dy(g.vy[c + 1] - g.vy[c]);
    int x = g.cell_begin[c];
    for (; x + V <= x1; x += V) {
      const FloatBatch a = FloatBatch::load_unaligned(g.col_weight + x);
      (vx + a * dx).store_unaligned(sx + x);
      (vy + a * dy).store_unaligned(sy + x);
    }
    row_coords_scalar(g, c, x, x1, sx, sy);
  }
}

template <>
void Warp<kLevel>::sample_u8(const SourcePlane& p, const float* sx, const float* sy, int n,
                             std::uint8_t* out) {
  sample(p, sx, sy, n, out);
}

template <>
void Warp<kLevel>::sample_u16(const SourcePlane& p, const float* sx, const float* sy, int n,
                              std::uint16_t* out) {
  sample(p, sx, sy, n, out);
}

}  // namespace dvs::video::warp_kernels
