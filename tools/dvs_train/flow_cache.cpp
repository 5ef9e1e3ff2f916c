#include "flow_cache.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "dvs/engine/io/weights_file.hpp"

namespace dvs::train_tool {
namespace {
constexpr char kMagic[8] = {'D', 'V', 'S', 'F', 'L', 'O', 'W', '1'};
}

std::string flow_cache_path(const std::string& dir, const std::string& key) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(key.data());
  const std::uint64_t h = engine::io::fnv1a64({bytes, key.size()});
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.flowcache", static_cast<unsigned long long>(h));
  return (std::filesystem::path(dir) / name).string();
}

std::optional<std::vector<std::vector<float>>> read_flow_cache(const std::string& path,
                                                               const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return std::nullopt;
  }
  char magic[8];
  std::uint64_t key_len = 0, count = 0;
  if (!in.read(magic, 8) || std::string(magic, 8) != std::string(kMagic, 8) ||
      !in.read(reinterpret_cast<char*>(&key_len), 8) || key_len != key.size()) {
    return std::nullopt;
  }
  std::string stored(key_len, '\0');
  if (!in.read(stored.data(), static_cast<std::streamsize>(key_len)) || stored != key ||
      !in.read(reinterpret_cast<char*>(&count), 8) || count > (1u << 24)) {
    return std::nullopt;
  }
  std::vector<std::vector<float>> flows(count);
  for (auto& f : flows) {
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), 8) || n > (1u << 28)) {
      return std::nullopt;
    }
    f.resize(n);
    if (!in.read(reinterpret_cast<char*>(f.data()), static_cast<std::streamsize>(n * 4))) {
      return std::nullopt;
    }
  }
  return flows;
}

void write_flow_cache(const std::string& path, const std::string& key,
                      const std::vector<std::vector<float>>& flows) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error("cannot write the flow cache " + tmp);
    }
    const std::uint64_t key_len = key.size(), count = flows.size();
    out.write(kMagic, 8);
    out.write(reinterpret_cast<const char*>(&key_len), 8);
    out.write(key.data(), static_cast<std::streamsize>(key.size()));
    out.write(reinterpret_cast<const char*>(&count), 8);
    for (const auto& f : flows) {
      const std::uint64_t n = f.size();
      out.write(reinterpret_cast<const char*>(&n), 8);
      out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(n * 4));
    }
    if (!out) {
      throw std::runtime_error("cannot write the flow cache " + tmp);
    }
  }
  std::filesystem::rename(tmp, path);  // readers never see half a file
}

}  // namespace dvs::train_tool
