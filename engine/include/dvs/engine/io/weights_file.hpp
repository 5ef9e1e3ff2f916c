#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/engine/io/bounded_read.hpp"
#include "dvs/engine/nn/network.hpp"
#include "dvs/engine/tensor.hpp"

namespace dvs::engine::io {

// The binary weight format, version 1: see engine/WEIGHTS_FORMAT.md.
inline constexpr std::uint32_t kWeightsVersion = 1;
inline constexpr char kWeightsMagic[4] = {'D', 'V', 'S', 'W'};
// load_weights refuses before reading a body: what is not a regular file, files over 256 MiB
// (dvs's models are about 1 MB) and files without the magic number.
inline constexpr ReadLimit kWeightFileLimit{"weight file", 256u << 20,
                                            std::string_view(kWeightsMagic, 4)};
inline constexpr std::string_view kArchitectureKey = "architecture";
inline constexpr std::string_view kArchitectureName = "dvs-stabnet";

// Any refusal to read a weight file; the message names the file, the place and what was expected.
class WeightFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WeightTensor {
  std::string name;
  Shape shape;
  std::vector<float> data;
};

struct WeightFile {
  std::map<std::string, std::string> header;  // architecture, hyper-parameters, notes
  std::vector<WeightTensor> tensors;
};

// A network's parameters are finite and within +-kMaxWeightMagnitude: a NaN or a 1e30 passes the
// checksum (the file is intact, its numbers are not) and gives NaN poses or saturated
// activations, black frames or another path with exit status 0. dvs's trained models stay below
// 0.32; an optimizer's moments (also stored as weight files) are not parameters and not checked.
inline constexpr float kMaxWeightMagnitude = 1000.0f;
// Throws WeightFileError naming `source`, the tensor, the element, its value and the limit.
void check_weight_values(const WeightTensor& tensor, std::string_view source);

// 64-bit FNV-1a, the format's checksum.
std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes);

std::vector<std::uint8_t> encode_weights(const WeightFile& file);
// Checks everything (magic, version, declared size, structure, checksum); `source` names the
// file in messages.
WeightFile decode_weights(std::span<const std::uint8_t> bytes, std::string_view source);

void save_weights(const std::string& path, const WeightFile& file);
WeightFile load_weights(const std::string& path);

// The network's parameters and configuration as a weight file (`extra` goes into the header).
WeightFile network_weights(nn::Network& net, const std::map<std::string, std::string>& extra = {});
// Copies the file's tensors into `net` after checking that the architecture and its
// configuration match, that every parameter is present once with its exact shape, and that its
// values pass check_weight_values.
void load_into(const WeightFile& file, nn::Network& net, std::string_view source);
// Builds the network the file describes (its header's configuration) and loads it. Every check
// runs before the network is allocated.
std::unique_ptr<nn::Network> network_from_weights(const WeightFile& file, std::string_view source);

}  // namespace dvs::engine::io
