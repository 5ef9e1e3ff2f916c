#include "dvs/engine/io/weights_file.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

namespace dvs::engine::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 16;
constexpr std::size_t kMaxTensors = 4096;
constexpr std::size_t kMaxNameBytes = 256;
constexpr std::uint8_t kDtypeFloat32 = 1;
// magic, version, file size, header length, tensor count ... checksum
constexpr std::size_t kFixedBytes = 4 + 4 + 8 + 4 + 4 + 8;

class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  }
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) { uint(v, 2); }
  void u32(std::uint32_t v) { uint(v, 4); }
  void u64(std::uint64_t v) { uint(v, 8); }
  void f32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  std::vector<std::uint8_t> out;

 private:
  void uint(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) {
      out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
  }
};

// Bounds-checked little-endian reads; every failure names the source and what was being read.
class Reader {
 public:
  Reader(std::span<const std::uint8_t> b, std::string_view source) : b_(b), source_(source) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw WeightFileError(std::string(source_) + ": " + what);
  }
  void need(std::size_t n, const std::string& what) const {
    if (n > b_.size() - pos_) {
      fail("truncated: " + what + " needs " + std::to_string(n) + " bytes at offset " +
           std::to_string(pos_) + ", only " + std::to_string(b_.size() - pos_) + " remain");
    }
  }
  std::uint64_t uint(int n, const std::string& what) {
    need(std::size_t(n), what);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      v |= std::uint64_t(b_[pos_ + std::size_t(i)]) << (8 * i);
    }
    pos_ += std::size_t(n);
    return v;
  }
  std::string text(std::size_t n, const std::string& what) {
    need(n, what);
    std::string s(reinterpret_cast<const char*>(b_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  const std::uint8_t* here() const { return b_.data() + pos_; }
  void skip(std::size_t n) { pos_ += n; }

 private:
  std::span<const std::uint8_t> b_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

std::string encode_header(const std::map<std::string, std::string>& header) {
  std::string s;
  for (const auto& [k, v] : header) {
    if (k.empty() || k.find_first_of("=\n") != std::string::npos ||
        v.find('\n') != std::string::npos) {
      throw WeightFileError("weight header: key '" + k + "' or its value contains '=' or newline");
    }
    s += k;
    s += '=';
    s += v;
    s += '\n';
  }
  return s;
}

std::map<std::string, std::string> decode_header(const std::string& text, const Reader& r) {
  std::map<std::string, std::string> out;
  std::size_t start = 0;
  int line = 1;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      r.fail("header line " + std::to_string(line) + " does not end with a newline");
    }
    const std::string entry = text.substr(start, end - start);
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) {
      r.fail("header line " + std::to_string(line) + " is not key=value: '" + entry + "'");
    }
    const std::string key = entry.substr(0, eq);
    if (!out.emplace(key, entry.substr(eq + 1)).second) {
      r.fail("header line " + std::to_string(line) + " repeats key '" + key + "'");
    }
    start = end + 1;
    ++line;
  }
  return out;
}

// Name and shape of every parameter of the network `config` describes, in file order.
std::vector<std::pair<std::string, Shape>> expected_parameters(const nn::NetworkConfig& c) {
  std::vector<std::pair<std::string, Shape>> out;
  int cin = c.in_channels;
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    const std::string n = "encoder.conv" + std::to_string(i);
    out.emplace_back(n + ".weight", Shape({c.conv_channels[i], cin, 3, 3}, Layout::kNCHW));
    out.emplace_back(n + ".bias", Shape({c.conv_channels[i]}));
    cin = c.conv_channels[i];
  }
  out.emplace_back("encoder.fc.weight", Shape({c.code, c.encoder_features()}));
  out.emplace_back("encoder.fc.bias", Shape({c.code}));
  int in = c.pose_features + c.code;
  for (std::size_t i = 0; i < c.lstm_hidden.size(); ++i) {
    const std::string n = "head.lstm" + std::to_string(i);
    const int h = c.lstm_hidden[i];
    out.emplace_back(n + ".w_ih", Shape({4 * h, in}));
    out.emplace_back(n + ".w_hh", Shape({4 * h, h}));
    out.emplace_back(n + ".b_ih", Shape({4 * h}));
    out.emplace_back(n + ".b_hh", Shape({4 * h}));
    in = h;
  }
  out.emplace_back("head.fc1.weight", Shape({c.fc_hidden, in}));
  out.emplace_back("head.fc1.bias", Shape({c.fc_hidden}));
  out.emplace_back("head.fc2.weight", Shape({c.out, c.fc_hidden}));
  out.emplace_back("head.fc2.bias", Shape({c.out}));
  return out;
}

nn::NetworkConfig config_of(const WeightFile& file, std::string_view source) {
  const auto arch = file.header.find(std::string(kArchitectureKey));
  if (arch == file.header.end() || arch->second != kArchitectureName) {
    throw WeightFileError(std::string(source) + ": header architecture is '" +
                          (arch == file.header.end() ? std::string("<missing>") : arch->second) +
                          "', expected '" + std::string(kArchitectureName) + "'");
  }
  try {
    return nn::NetworkConfig::from_map(file.header);
  } catch (const std::invalid_argument& e) {
    throw WeightFileError(std::string(source) + ": " + e.what());
  }
}

// Every expected tensor present once with its exact shape, and nothing else.
void check_tensors(const WeightFile& file, const nn::NetworkConfig& config,
                   std::string_view source) {
  const auto expected = expected_parameters(config);
  std::map<std::string, const WeightTensor*> by_name;
  for (const WeightTensor& t : file.tensors) {
    by_name[t.name] = &t;
  }
  for (const auto& [name, shape] : expected) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) {
      throw WeightFileError(std::string(source) + ": tensor '" + name + "' is missing (expected " +
                            shape.to_string() + ")");
    }
    if (!it->second->shape.same_dims(shape)) {
      throw WeightFileError(std::string(source) + ": tensor '" + name + "' has shape " +
                            it->second->shape.to_string() + ", expected " + shape.to_string());
    }
    check_weight_values(*it->second, source);
    by_name.erase(it);
  }
  if (!by_name.empty()) {
    throw WeightFileError(std::string(source) + ": tensor '" + by_name.begin()->first +
                          "' is not a parameter of this network");
  }
}

}  // namespace

void check_weight_values(const WeightTensor& t, std::string_view source) {
  for (std::size_t i = 0; i < t.data.size(); ++i) {
    const float v = t.data[i];
    if (!(std::fabs(v) <= kMaxWeightMagnitude)) {  // NaN fails too
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
      throw WeightFileError(std::string(source) + ": tensor '" + t.name + "' element " +
                            std::to_string(i) + " is " + buf +
                            "; expected finite weights within +-" +
                            std::to_string(static_cast<int>(kMaxWeightMagnitude)) +
                            " (a trained network's are below 1; this one would give NaN or "
                            "saturated outputs: a damaged or wrongly exported file)");
    }
  }
}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::vector<std::uint8_t> encode_weights(const WeightFile& file) {
  Writer w;
  w.bytes(kWeightsMagic, 4);
  w.u32(kWeightsVersion);
  w.u64(0);  // file size, patched below
  const std::string header = encode_header(file.header);
  if (header.size() > kMaxHeaderBytes || file.tensors.size() > kMaxTensors) {
    throw WeightFileError("weight file: header or tensor count over the format's limits");
  }
  w.u32(static_cast<std::uint32_t>(header.size()));
  w.bytes(header.data(), header.size());
  w.u32(static_cast<std::uint32_t>(file.tensors.size()));
  for (const WeightTensor& t : file.tensors) {
    if (t.name.empty() || t.name.size() > kMaxNameBytes || t.shape.rank < 1 ||
        static_cast<std::int64_t>(t.data.size()) != t.shape.numel()) {
      throw WeightFileError("weight file: tensor '" + t.name + "' has a bad name, rank or size");
    }
    w.u16(static_cast<std::uint16_t>(t.name.size()));
    w.bytes(t.name.data(), t.name.size());
    w.u8(kDtypeFloat32);
    w.u8(static_cast<std::uint8_t>(t.shape.rank));
    for (int d = 0; d < t.shape.rank; ++d) {
      w.u64(static_cast<std::uint64_t>(t.shape[d]));
    }
    for (float v : t.data) {
      w.f32(v);
    }
  }
  const std::uint64_t size = w.out.size() + 8;
  for (int i = 0; i < 8; ++i) {
    w.out[8 + std::size_t(i)] = static_cast<std::uint8_t>(size >> (8 * i));
  }
  w.u64(fnv1a64(w.out));
  return std::move(w.out);
}

WeightFile decode_weights(std::span<const std::uint8_t> bytes, std::string_view source) {
  Reader r(bytes, source);
  const std::string magic = r.text(4, "the magic number");
  if (std::memcmp(magic.data(), kWeightsMagic, 4) != 0) {
    r.fail("not a dvs weight file (magic is not 'DVSW')");
  }
  const auto version = static_cast<std::uint32_t>(r.uint(4, "the version"));
  if (version != kWeightsVersion) {
    r.fail("unsupported version " + std::to_string(version) + " (this build reads version " +
           std::to_string(kWeightsVersion) + ")");
  }
  const std::uint64_t declared = r.uint(8, "the file size");
  if (declared != bytes.size()) {
    r.fail((declared > bytes.size() ? "truncated: " : "trailing data: ") +
           std::string("the file ") + "declares " + std::to_string(declared) + " bytes but has " +
           std::to_string(bytes.size()));
  }
  if (bytes.size() < kFixedBytes) {
    r.fail("truncated: smaller than the fixed fields");
  }
  // The structure is checked first (its messages say where), then the checksum.
  const std::span<const std::uint8_t> body = bytes.first(bytes.size() - 8);
  Reader tail(bytes.subspan(bytes.size() - 8), source);
  const std::uint64_t stored = tail.uint(8, "the checksum");
  Reader b(body, source);
  b.skip(16);
  WeightFile file;
  const std::size_t header_len = b.uint(4, "the header length");
  if (header_len > kMaxHeaderBytes) {
    b.fail("header length " + std::to_string(header_len) + " is over the limit " +
           std::to_string(kMaxHeaderBytes));
  }
  file.header = decode_header(b.text(header_len, "the header"), b);
  const std::size_t count = b.uint(4, "the tensor count");
  if (count > kMaxTensors) {
    b.fail("tensor count " + std::to_string(count) + " is over the limit " +
           std::to_string(kMaxTensors));
  }
  std::set<std::string> names;
  for (std::size_t t = 0; t < count; ++t) {
    const std::string which = "tensor #" + std::to_string(t);
    const std::size_t name_len = b.uint(2, which + " name length");
    if (name_len == 0 || name_len > kMaxNameBytes) {
      b.fail(which + " has a name of " + std::to_string(name_len) + " bytes (1.." +
             std::to_string(kMaxNameBytes) + " allowed)");
    }
    WeightTensor wt;
    wt.name = b.text(name_len, which + " name");
    const std::string named = "tensor '" + wt.name + "'";
    if (!names.insert(wt.name).second) {
      b.fail(named + " appears twice");
    }
    const auto dtype = b.uint(1, named + " dtype");
    if (dtype != kDtypeFloat32) {
      b.fail(named + " has dtype " + std::to_string(dtype) + ", expected 1 (float32)");
    }
    const auto rank = static_cast<int>(b.uint(1, named + " rank"));
    if (rank < 1 || rank > 4) {
      b.fail(named + " has rank " + std::to_string(rank) + ", expected 1..4");
    }
    std::uint64_t numel = 1;
    for (int d = 0; d < rank; ++d) {
      const std::uint64_t dim = b.uint(8, named + " dimension " + std::to_string(d));
      if (dim == 0 || dim > (b.remaining() / 4) || numel > b.remaining() / 4 / dim) {
        b.fail("truncated or corrupt: " + named + " dimension " + std::to_string(d) + " = " +
               std::to_string(dim) + " does not fit the " + std::to_string(b.remaining()) +
               " bytes left");
      }
      wt.shape.dims[std::size_t(d)] = static_cast<std::int64_t>(dim);
      numel *= dim;
    }
    wt.shape.rank = rank;
    wt.shape.layout = rank == 4 ? Layout::kNCHW : (rank == 2 ? Layout::kNC : Layout::kFlat);
    b.need(numel * 4, named + " data (" + wt.shape.to_string() + " float32)");
    wt.data.resize(numel);
    for (std::uint64_t i = 0; i < numel; ++i) {
      std::uint32_t u = 0;
      std::memcpy(&u, b.here() + i * 4, 4);  // the format is little-endian, as are our targets
      std::memcpy(&wt.data[i], &u, 4);
    }
    b.skip(numel * 4);
    file.tensors.push_back(std::move(wt));
  }
  if (b.remaining() != 0) {
    b.fail(std::to_string(b.remaining()) + " unexpected bytes after the last tensor");
  }
  const std::uint64_t computed = fnv1a64(body);
  if (computed != stored) {
    r.fail("checksum mismatch (file corrupted): stored " + std::to_string(stored) + ", computed " +
           std::to_string(computed));
  }
  return file;
}

void save_weights(const std::string& path, const WeightFile& file) {
  const auto bytes = encode_weights(file);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw WeightFileError(path + ": cannot write");
  }
}

WeightFile load_weights(const std::string& path) {
  std::string bytes;
  try {
    bytes = read_file_bounded(path, kWeightFileLimit);
  } catch (const InputError& e) {
    throw WeightFileError(e.what());
  }
  return decode_weights(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path);
}

WeightFile network_weights(nn::Network& net, const std::map<std::string, std::string>& extra) {
  WeightFile file;
  file.header = extra;
  for (const auto& [k, v] : net.config().to_map()) {
    file.header[k] = v;
  }
  file.header[std::string(kArchitectureKey)] = std::string(kArchitectureName);
  for (Parameter* p : net.parameters()) {
    file.tensors.push_back(
        {p->name, p->value.shape(),
         std::vector<float>(p->value.data(), p->value.data() + p->value.numel())});
  }
  return file;
}

void load_into(const WeightFile& file, nn::Network& net, std::string_view source) {
  const nn::NetworkConfig config = config_of(file, source);
  if (config.to_map() != net.config().to_map()) {
    throw WeightFileError(std::string(source) +
                          ": the file's network configuration differs from the network's");
  }
  check_tensors(file, config, source);
  for (Parameter* p : net.parameters()) {
    for (const WeightTensor& t : file.tensors) {
      if (t.name == p->name) {
        std::memcpy(p->value.data(), t.data.data(), t.data.size() * sizeof(float));
        ++p->version;
      }
    }
  }
}

std::unique_ptr<nn::Network> network_from_weights(const WeightFile& file, std::string_view source) {
  const nn::NetworkConfig config = config_of(file, source);
  check_tensors(file, config, source);
  auto net = std::make_unique<nn::Network>(config);
  load_into(file, *net, source);
  return net;
}

}  // namespace dvs::engine::io
