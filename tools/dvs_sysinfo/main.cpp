// Prints what this build of dvs will run on this machine: the SIMD levels it carries, which of
// them the CPU supports, and which one the kernels dispatch to.
#include <cstdio>
#include <string>

#include "dvs/engine/simd/level.hpp"
#include "dvs/tools/cli.hpp"

namespace {

constexpr const char* kHelp = R"(usage: dvs_sysinfo

Prints the SIMD instruction sets compiled into dvs, which ones this CPU supports, and the one
the engine's kernels use.
)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  dvs::tools::configure(app, "dvs_sysinfo", kHelp);
  if (const auto status = dvs::tools::parse(app, argc, argv))
    return *status;
  std::printf("compiled SIMD levels:");
  for (dvs::simd::Level level : dvs::simd::compiled_levels()) {
    std::printf(" %s%s", std::string(dvs::simd::level_name(level)).c_str(),
                dvs::simd::cpu_supports(level) ? "" : "(unsupported here)");
  }
  std::printf("\nkernels use: %s\n",
              std::string(dvs::simd::level_name(dvs::simd::best_level())).c_str());
  return 0;
}
