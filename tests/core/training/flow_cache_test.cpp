// dvs_train's flow cache: a file that was damaged (a NaN written over its data, a cut), or whose
// input changed, is never used; a good one reads back exactly.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "dvs/core/training/flow_cache.hpp"

namespace dvs::core::training {
namespace {

// A per-run scratch folder under the system temp dir.
std::filesystem::path scratch(const std::string& suite) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("dvs_" + suite + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

namespace fs = std::filesystem;

std::vector<std::vector<float>> some_flows() {
  std::vector<std::vector<float>> flows(4);
  for (std::size_t k = 1; k < flows.size(); ++k) {
    for (int i = 0; i < 64; ++i) {
      flows[k].push_back(0.01f * static_cast<float>(i) - static_cast<float>(k));
    }
  }
  return flows;
}

TEST(FlowCache, ReadsBackExactlyAndMissesOnAnotherKey) {
  const auto dir = scratch("flow_cache_roundtrip");
  const std::string key = "video|16x8|x.mp4:1:2:abc";
  const std::string path = flow_cache_path(dir.string(), key);
  write_flow_cache(path, key, some_flows());
  std::string problem;
  const auto back = read_flow_cache(path, key, &problem);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, some_flows());
  EXPECT_EQ(problem, "");
  EXPECT_FALSE(read_flow_cache(path, key + "|other", &problem));
  EXPECT_EQ(problem, "");  // a plain miss, nothing wrong with the file
  EXPECT_FALSE(read_flow_cache((dir / "none.flowcache").string(), key));
  fs::remove_all(dir);
}

// Flows cached by a build whose flow computation differed (another kFlowInputVersion) are a
// plain miss, never handed out.
TEST(FlowCache, FlowsOfAnotherFlowInputVersionMiss) {
  const auto dir = scratch("flow_cache_version");
  const std::string what = "video|16x8|x.mp4:1:2:abc";
  const std::string old_key = flow_cache_key(kFlowInputVersion, what);
  const std::string new_key = flow_cache_key(kFlowInputVersion + 1, what);
  EXPECT_NE(old_key, new_key);
  EXPECT_NE(flow_cache_path(dir.string(), old_key), flow_cache_path(dir.string(), new_key));
  const std::string path = flow_cache_path(dir.string(), old_key);
  write_flow_cache(path, old_key, some_flows());
  ASSERT_TRUE(read_flow_cache(path, old_key));
  // Even read from the old file (a hash collision, or a path computed from the old key).
  std::string problem;
  EXPECT_FALSE(read_flow_cache(path, new_key, &problem));
  EXPECT_EQ(problem, "");
  EXPECT_FALSE(read_flow_cache(flow_cache_path(dir.string(), new_key), new_key));
  fs::remove_all(dir);
}

TEST(FlowCache, ANaNWrittenOverTheDataOrACutFileIsRefused) {
  const auto dir = scratch("flow_cache_damage");
  const std::string key = "paper|16x8|a";
  const std::string path = flow_cache_path(dir.string(), key);
  write_flow_cache(path, key, some_flows());
  const auto size = fs::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    f.seekp(static_cast<std::streamoff>(size - 8 - 4 * 10));  // a value of the last flow
    f.write(reinterpret_cast<const char*>(&nan), 4);
  }
  std::string problem;
  EXPECT_FALSE(read_flow_cache(path, key, &problem));
  EXPECT_NE(problem.find("checksum mismatch"), std::string::npos) << problem;
  write_flow_cache(path, key, some_flows());
  fs::resize_file(path, size - 3);
  EXPECT_FALSE(read_flow_cache(path, key, &problem));
  EXPECT_NE(problem.find("truncated"), std::string::npos) << problem;
  // Non-finite flows are never written in the first place.
  auto bad = some_flows();
  bad[2][5] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(write_flow_cache(path, key, bad), std::runtime_error);
  fs::remove_all(dir);
}

TEST(FlowCache, AnInputReplacedWithTheSameSizeAndTimeIsAnotherIdentity) {
  const auto dir = scratch("flow_cache_identity");
  const fs::path input = dir / "clip.mp4";
  std::ofstream(input, std::ios::binary) << std::string(5000, 'a');
  const std::string before = input_identity(input.string());
  EXPECT_EQ(before, input_identity(input.string()));
  const auto stamp = fs::last_write_time(input);
  std::ofstream(input, std::ios::binary) << std::string(4999, 'a') << 'b';
  fs::last_write_time(input, stamp);  // what a copy that keeps times would leave
  EXPECT_NE(input_identity(input.string()), before);
  fs::remove_all(dir);
}

// The fuzz seed is a cache written to the format by hand (tests/fuzz/corpus): it must stay valid.
TEST(FlowCache, TheFuzzSeedIsAValidFile) {
  const std::string seed =
      std::string(DVS_SOURCE_DIR) + "/tests/fuzz/corpus/train_flow_cache/three_frames.flowcache";
  std::string problem;
  const auto flows = read_flow_cache(seed, "fuzz|16x8", &problem);
  ASSERT_TRUE(flows) << problem;
  ASSERT_EQ(flows->size(), 3u);
  EXPECT_EQ((*flows)[1], (std::vector<float>{0.5f, -1.0f, 2.0f, 0.25f}));
  EXPECT_EQ((*flows)[2], std::vector<float>(8, 1.0f));
}

}  // namespace
}  // namespace dvs::core::training
