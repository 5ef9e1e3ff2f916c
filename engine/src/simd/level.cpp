#include "dvs/engine/simd/level.hpp"

#include <array>
#include <xsimd/xsimd.hpp>

namespace dvs::simd {
namespace {

#if defined(__x86_64__)
constexpr std::array kCompiled{Level::kSse2, Level::kAvx2Fma, Level::kAvx512};
#elif defined(__aarch64__)
constexpr std::array kCompiled{Level::kNeon64};
#else
#error "dvs: unsupported processor"
#endif

Level detect_best() {
  Level best = kCompiled.front();
  for (Level level : kCompiled) {
    if (cpu_supports(level)) {
      best = level;
    }
  }
  return best;
}

}  // namespace

std::string_view level_name(Level level) {
  switch (level) {
    case Level::kSse2:
      return "sse2";
    case Level::kAvx2Fma:
      return "avx2";
    case Level::kAvx512:
      return "avx512";
    case Level::kNeon64:
      return "neon64";
  }
  return "unknown";
}

std::optional<Level> parse_level(std::string_view name) {
  for (Level level : {Level::kSse2, Level::kAvx2Fma, Level::kAvx512, Level::kNeon64}) {
    if (name == level_name(level)) {
      return level;
    }
  }
  return std::nullopt;
}

std::span<const Level> compiled_levels() {
  return kCompiled;
}

bool cpu_supports(Level level) {
#if defined(__x86_64__)
  const auto cpu = xsimd::available_architectures();
  switch (level) {
    case Level::kSse2:
      return true;
    case Level::kAvx2Fma:
      return cpu.fma3_avx2 != 0;
    case Level::kAvx512:
      return cpu.avx512f && cpu.avx512cd && cpu.avx512dq && cpu.avx512bw && cpu.fma3_avx2;
    default:
      return false;
  }
#elif defined(__aarch64__)
  return level == Level::kNeon64;
#endif
}

Level best_level() {
  static const Level best = detect_best();
  return best;
}

}  // namespace dvs::simd
