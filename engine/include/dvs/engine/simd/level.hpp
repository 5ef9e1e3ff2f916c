#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace dvs::simd {

// An instruction set that the engine's kernels are compiled for. Every kernel exists once per
// level that the build targets (see cmake/DvsSimd.cmake); which one runs is chosen at run time.
enum class Level {
  kSse2,     // x86-64 baseline: runs on every x86-64 CPU
  kAvx2Fma,  // AVX2 with FMA3
  kAvx512,   // AVX-512 F/CD/DQ/BW/VL
  kNeon64,   // aarch64 baseline
};

std::string_view level_name(Level level);
std::optional<Level> parse_level(std::string_view name);

// The levels this binary carries code for, lowest first.
std::span<const Level> compiled_levels();

// Whether this CPU (and OS) can execute `level`'s code.
bool cpu_supports(Level level);

// The highest compiled level this CPU supports; computed once, never changes afterwards.
Level best_level();

}  // namespace dvs::simd
