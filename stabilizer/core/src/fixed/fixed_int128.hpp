#pragma once

// 128-bit integers for the integer-only path (GCC/Clang extension; integer registers only).

#include <cstdint>

namespace dvs::core::fx {

__extension__ typedef __int128 int128;
__extension__ typedef unsigned __int128 uint128;

// Round half up, then arithmetic shift right by s (s >= 1).
inline int128 round_shift(int128 v, int s) {
  return (v + (int128{1} << (s - 1))) >> s;
}

// Rounded division, half away from zero; den > 0. Uses a 64-bit divide when the operands allow
// (a 128-bit one is a library call several times slower).
inline int128 round_div(int128 num, int128 den) {
  const int128 mag = (num >= 0 ? num : -num) + den / 2;
  if (mag <= INT64_MAX && den <= INT64_MAX) {
    const auto q = static_cast<std::int64_t>(mag) / static_cast<std::int64_t>(den);
    return num >= 0 ? q : -q;
  }
  return num >= 0 ? mag / den : -(mag / den);
}

}  // namespace dvs::core::fx
