// Feeds arbitrary bytes to dvs_train's flow-cache reader, as a file on disk (its only input):
// it must refuse or read, never crash or allocate what the file cannot hold.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "dvs/core/training/flow_cache.hpp"

namespace {

const std::string& scratch_file() {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("dvs_fuzz_flow_cache_" + std::to_string(::getpid())))
                                      .string();
  // Registered after `path` is built, so it runs before `path` is destroyed.
  static const bool cleaned_at_exit = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    });
    return true;
  }();
  (void)cleaned_at_exit;
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The key the corpus files were written with; any other key is a plain miss.
  const std::string key = "fuzz|16x8";
  {
    std::ofstream out(scratch_file(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  std::string problem;
  if (const auto flows = dvs::core::training::read_flow_cache(scratch_file(), key, &problem)) {
    for (const auto& f : *flows) {
      for (const float x : f) {
        if (!std::isfinite(x)) {
          __builtin_trap();  // the reader promised finite values
        }
      }
    }
    // What reads back must survive its own writer.
    dvs::core::training::write_flow_cache(scratch_file(), key, *flows);
  }
  return 0;
}
