#include "dvs/core/training/flow_cache.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "dvs/core/io/output_file.hpp"
#include "dvs/engine/io/weights_file.hpp"

namespace dvs::core::training {
namespace {

// Version 2 added the trailing checksum; version-1 files are misses.
constexpr char kMagic[8] = {'D', 'V', 'S', 'F', 'L', 'O', 'W', '2'};

// 64-bit FNV-1a, fed piece by piece.
class Fnv1a {
 public:
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ = (h_ ^ p[i]) * 0x100000001b3ULL;
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

bool all_finite(const std::vector<float>& v) {
  for (const float x : v) {
    if (!std::isfinite(x)) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string input_identity(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto time = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  Fnv1a h;
  std::ifstream in(path, std::ios::binary);
  constexpr std::size_t kSpan = 1 << 20;
  std::vector<char> buf(kSpan);
  in.read(buf.data(), kSpan);
  h.add(buf.data(), static_cast<std::size_t>(in.gcount()));
  if (!ec && size > 2 * kSpan) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(size - kSpan));
    in.read(buf.data(), kSpan);
    h.add(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.value()));
  return path + ":" + std::to_string(size) + ":" + std::to_string(time) + ":" + hex;
}

std::string flow_cache_key(int flow_input_version, const std::string& what) {
  return "flowv" + std::to_string(flow_input_version) + "|" + what;
}

std::string flow_cache_path(const std::string& dir, const std::string& key) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(key.data());
  const std::uint64_t h = engine::io::fnv1a64({bytes, key.size()});
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.flowcache", static_cast<unsigned long long>(h));
  return (std::filesystem::path(dir) / name).string();
}

std::optional<std::vector<std::vector<float>>> read_flow_cache(const std::string& path,
                                                               const std::string& key,
                                                               std::string* problem) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (!in || ec) {
    return std::nullopt;
  }
  // Sizes read from the file are held to the bytes left in it before anything is allocated.
  const auto left = [&] { return file_size - static_cast<std::uintmax_t>(in.tellg()); };
  const auto refuse =
      [&](const std::string& why) -> std::optional<std::vector<std::vector<float>>> {
    if (problem) {
      *problem = path + ": " + why;
    }
    return std::nullopt;
  };
  Fnv1a sum;
  const auto read = [&](void* dst, std::size_t n) {
    if (!in.read(static_cast<char*>(dst), static_cast<std::streamsize>(n))) {
      return false;
    }
    sum.add(dst, n);
    return true;
  };
  char magic[8];
  std::uint64_t key_len = 0, count = 0;
  if (!read(magic, 8) || std::string(magic, 8) != std::string(kMagic, 8) || !read(&key_len, 8) ||
      key_len != key.size()) {
    return std::nullopt;  // another format version or another key: a plain miss
  }
  std::string stored(key_len, '\0');
  if (!read(stored.data(), key_len) || stored != key) {
    return std::nullopt;
  }
  if (!read(&count, 8) || count > left() / 8) {
    return refuse("truncated or damaged (frame count)");
  }
  std::vector<std::vector<float>> flows(count);
  for (auto& f : flows) {
    std::uint64_t n = 0;
    if (!read(&n, 8) || n > left() / 4) {
      return refuse("truncated or damaged (flow size)");
    }
    f.resize(n);
    if (!read(f.data(), n * 4)) {
      return refuse("truncated");
    }
  }
  const std::uint64_t expected = sum.value();
  std::uint64_t stored_sum = 0;
  if (!in.read(reinterpret_cast<char*>(&stored_sum), 8)) {
    return refuse("truncated (no checksum)");
  }
  if (stored_sum != expected) {
    return refuse("checksum mismatch (the file was changed or damaged)");
  }
  if (in.peek() != std::char_traits<char>::eof()) {
    return refuse("trailing bytes after the checksum");
  }
  for (std::size_t k = 0; k < flows.size(); ++k) {
    if (!all_finite(flows[k])) {
      return refuse("non-finite flow values at frame " + std::to_string(k));
    }
  }
  return flows;
}

void write_flow_cache(const std::string& path, const std::string& key,
                      const std::vector<std::vector<float>>& flows) {
  for (std::size_t k = 0; k < flows.size(); ++k) {
    if (!all_finite(flows[k])) {
      throw std::runtime_error("flow cache " + path + ": non-finite flow values at frame " +
                               std::to_string(k) + " (not cached)");
    }
  }
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::string bytes;
  Fnv1a sum;
  const auto write = [&](const void* src, std::size_t n) {
    bytes.append(static_cast<const char*>(src), n);
    sum.add(src, n);
  };
  const std::uint64_t key_len = key.size(), count = flows.size();
  write(kMagic, 8);
  write(&key_len, 8);
  write(key.data(), key.size());
  write(&count, 8);
  for (const auto& f : flows) {
    const std::uint64_t n = f.size();
    write(&n, 8);
    write(f.data(), n * 4);
  }
  const std::uint64_t checksum = sum.value();
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  // Under a unique temporary name, renamed when whole: readers never see half a file.
  write_file_safely(path, bytes, Overwrite::kYes);
}

}  // namespace dvs::core::training
