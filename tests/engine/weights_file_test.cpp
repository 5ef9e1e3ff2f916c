#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/nn/network.hpp"

namespace dvs::engine::io {
namespace {

nn::NetworkConfig small_config() {
  nn::NetworkConfig c;
  c.in_channels = 2;
  c.in_h = 8;
  c.in_w = 8;
  c.conv_channels = {3, 4};
  c.pool = 4;
  c.code = 5;
  c.pose_features = 3;
  c.lstm_hidden = {6};
  c.fc_hidden = 7;
  return c;
}

std::string message_of(const std::vector<std::uint8_t>& bytes) {
  try {
    const WeightFile f = decode_weights(bytes, "w.dvsw");
    network_from_weights(f, "w.dvsw");
  } catch (const WeightFileError& e) {
    return e.what();
  }
  return "";
}

void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) {
    b[at + std::size_t(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

// Re-seals a deliberately edited file (size field and checksum) so a structural check, not the
// checksum, has to catch the edit.
void reseal(std::vector<std::uint8_t>& b) {
  put_u64(b, 8, b.size());
  put_u64(b, b.size() - 8, fnv1a64(std::span(b).first(b.size() - 8)));
}

TEST(WeightFile, RoundTripThroughBytesAndDisk) {
  nn::Network net(small_config());
  net.init(42);
  const WeightFile file = network_weights(net, {{"trained_by", "test"}});
  const auto bytes = encode_weights(file);
  const WeightFile back = decode_weights(bytes, "mem");
  EXPECT_EQ(back.header.at("trained_by"), "test");
  EXPECT_EQ(back.header.at("architecture"), "dvs-stabnet");
  auto loaded = network_from_weights(back, "mem");
  auto a = net.parameters();
  auto b = loaded->parameters();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]->name, b[i]->name);
    ASSERT_TRUE(a[i]->value.shape().same_dims(b[i]->value.shape()));
    for (std::int64_t k = 0; k < a[i]->value.numel(); ++k) {
      ASSERT_EQ(a[i]->value[k], b[i]->value[k]) << a[i]->name;
    }
  }
  const std::string path = ::testing::TempDir() + "/roundtrip.dvsw";
  save_weights(path, file);
  EXPECT_EQ(encode_weights(load_weights(path)), bytes);
  std::remove(path.c_str());
}

TEST(WeightFile, RefusesEveryTruncation) {
  nn::Network net(small_config());
  net.init(1);
  const auto bytes = encode_weights(network_weights(net));
  for (std::size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 37)) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + n);
    EXPECT_NE(message_of(cut).find("w.dvsw"), std::string::npos) << n;
  }
  // A truncated file re-sealed to look whole is caught by the structure, naming the tensor.
  std::vector<std::uint8_t> cut(bytes.begin(), bytes.end() - 8 - 8);
  cut.resize(cut.size() + 8);
  reseal(cut);
  const std::string m = message_of(cut);
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  EXPECT_NE(m.find("head.fc2.bias"), std::string::npos) << m;
}

TEST(WeightFile, RefusesCorruptionWrongVersionAndWrongMagic) {
  nn::Network net(small_config());
  net.init(2);
  const auto bytes = encode_weights(network_weights(net));
  auto flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_NE(message_of(flipped).find("checksum mismatch"), std::string::npos);
  auto version = bytes;
  version[4] = 2;
  EXPECT_NE(message_of(version).find("unsupported version 2"), std::string::npos);
  auto magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(message_of(magic).find("magic"), std::string::npos);
  auto longer = bytes;
  longer.push_back(0);
  EXPECT_NE(message_of(longer).find("trailing data"), std::string::npos);
}

TEST(WeightFile, RefusesWrongShapeMissingAndExtraTensorsByName) {
  nn::Network net(small_config());
  net.init(3);
  WeightFile file = network_weights(net);
  for (auto& t : file.tensors) {
    if (t.name == "head.lstm0.w_hh") {
      t.shape = Shape({24, 5});
      t.data.resize(120);
    }
  }
  std::string m = message_of(encode_weights(file));
  EXPECT_NE(m.find("'head.lstm0.w_hh' has shape [24,5], expected [24,6]"), std::string::npos) << m;

  file = network_weights(net);
  file.tensors.pop_back();
  m = message_of(encode_weights(file));
  EXPECT_NE(m.find("'head.fc2.bias' is missing (expected [4])"), std::string::npos) << m;

  file = network_weights(net);
  file.tensors.push_back({"extra", Shape({1}), {1.0f}});
  m = message_of(encode_weights(file));
  EXPECT_NE(m.find("'extra' is not a parameter"), std::string::npos) << m;

  file = network_weights(net);
  file.header["architecture"] = "other";
  m = message_of(encode_weights(file));
  EXPECT_NE(m.find("expected 'dvs-stabnet'"), std::string::npos) << m;

  // A network of another configuration refuses the file.
  nn::NetworkConfig other = small_config();
  other.fc_hidden = 9;
  nn::Network net2(other);
  EXPECT_THROW(load_into(network_weights(net), net2, "mem"), WeightFileError);
}

// The checksum passes (the file is intact), the numbers do not: refused when loaded into a network,
// naming the tensor and the element. The edges of the range pass.
TEST(WeightFile, RefusesNonFiniteAndHugeParameters) {
  nn::Network net(small_config());
  net.init(3);
  for (const float v : {kMaxWeightMagnitude, -kMaxWeightMagnitude, 0.0f}) {
    WeightFile file = network_weights(net);
    file.tensors[1].data[2] = v;
    EXPECT_EQ(message_of(encode_weights(file)), "") << v;
  }
  for (const float v : {std::nextafter(kMaxWeightMagnitude, 2e3f), -1e30f, std::nanf(""),
                        std::numeric_limits<float>::infinity()}) {
    WeightFile file = network_weights(net);
    file.tensors[1].data[2] = v;
    const std::string m = message_of(encode_weights(file));
    EXPECT_NE(m.find("w.dvsw: tensor '" + file.tensors[1].name + "' element 2 is "),
              std::string::npos)
        << v << ": " << m;
    EXPECT_NE(m.find("finite weights within +-1000"), std::string::npos) << m;
    EXPECT_THROW(load_into(file, net, "mem"), WeightFileError) << v;
  }
  // An optimizer's moments (not parameters) are read as they are.
  WeightFile moments = network_weights(net);
  moments.tensors[0].data[0] = 1e30f;
  EXPECT_NO_THROW(decode_weights(encode_weights(moments), "m.adam"));
}

TEST(WeightFile, ChecksumIsFnv1a64) {
  const std::uint8_t a[] = {'a'};
  EXPECT_EQ(fnv1a64({}), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64(a), 0xaf63dc4c8601ec8cull);
}

}  // namespace
}  // namespace dvs::engine::io
