#pragma once

// Included only by kernel sources that dvs_add_simd_kernels compiles once per instruction set.
// It maps the DVS_SIMD_ARCH_<name> macro of the generated file to an xsimd architecture and to
// the matching dvs::simd::Level, so a kernel is written once against `Arch` and `kLevel`.

// GCC 12's AVX-512 intrinsic headers start some intrinsics from _mm512_undefined_*(), which its
// flow analysis then reports as uninitialized once xsimd's math (exp, tanh, max) is inlined.
// Kernel sources only: the warning is a known false positive there.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <xsimd/xsimd.hpp>

#include "dvs/engine/simd/level.hpp"

namespace dvs::simd::this_arch {
#if defined(DVS_SIMD_ARCH_avx512)
using Arch = xsimd::avx512bw;
inline constexpr Level kLevel = Level::kAvx512;
#elif defined(DVS_SIMD_ARCH_avx2)
using Arch = xsimd::fma3<xsimd::avx2>;
inline constexpr Level kLevel = Level::kAvx2Fma;
#elif defined(DVS_SIMD_ARCH_sse2)
using Arch = xsimd::sse2;
inline constexpr Level kLevel = Level::kSse2;
#elif defined(DVS_SIMD_ARCH_neon64)
using Arch = xsimd::neon64;
inline constexpr Level kLevel = Level::kNeon64;
#else
#error "arch.hpp is for kernel sources built through dvs_add_simd_kernels"
#endif
using FloatBatch = xsimd::batch<float, Arch>;
inline constexpr std::size_t kFloatLanes = FloatBatch::size;
}  // namespace dvs::simd::this_arch
