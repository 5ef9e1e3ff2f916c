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

// Rounded division, half away from zero; den > 0.
inline int128 round_div(int128 num, int128 den) {
  return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

}  // namespace dvs::core::fx
