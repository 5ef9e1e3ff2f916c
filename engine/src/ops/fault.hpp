#pragma once

// Test-only fault injection, to show that the test suite catches a broken backward kernel. Only
// a build configured with -DDVS_FAULT_INJECTION=ON (never a normal or CI build) has it: there,
// DVS_FAULT_KERNEL=<name> in the environment negates the output of the kernel called <name>
// after it ran (names: the negate_if calls in src/ops/*.cpp). Elsewhere negate_if is empty.

#include <cstddef>
#if defined(DVS_FAULT_INJECTION)
#include <cstdlib>
#include <cstring>
#endif

namespace dvs::engine::fault {

#if defined(DVS_FAULT_INJECTION)
inline void negate_if(const char* kernel, float* p, std::size_t n) {
  static const char* const chosen = std::getenv("DVS_FAULT_KERNEL");
  if (p == nullptr || chosen == nullptr || std::strcmp(chosen, kernel) != 0) {
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = -p[i];
  }
}
#else
inline void negate_if(const char*, float*, std::size_t) {}
#endif

}  // namespace dvs::engine::fault
