// Prints what this build of dvs will run on this machine: the SIMD levels it carries, which of
// them the CPU supports, and which one the kernels dispatch to.
#include <cstdio>
#include <cstring>
#include <string>

#include "dvs/engine/simd/level.hpp"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf(
          "usage: dvs_sysinfo\n"
          "Prints the SIMD instruction sets compiled into dvs, which ones this CPU supports,\n"
          "and the one the engine's kernels use.\n");
      return 0;
    }
    std::fprintf(stderr, "dvs_sysinfo: unknown argument '%s' (try --help)\n", argv[i]);
    return 2;
  }
  std::printf("compiled SIMD levels:");
  for (dvs::simd::Level level : dvs::simd::compiled_levels()) {
    std::printf(" %s%s", std::string(dvs::simd::level_name(level)).c_str(),
                dvs::simd::cpu_supports(level) ? "" : "(unsupported here)");
  }
  std::printf("\nkernels use: %s\n",
              std::string(dvs::simd::level_name(dvs::simd::best_level())).c_str());
  return 0;
}
