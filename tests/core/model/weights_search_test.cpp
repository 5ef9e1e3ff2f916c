// The weight-file search order of find_default_weights (weights_search.hpp), on a scratch tree
// laid out like an install: <root>/bin (the executable), <root>/share/dvs, plus other folders.
#include "dvs/core/model/weights_search.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace dvs::core::model {
namespace {

namespace fs = std::filesystem;

class ScratchTree : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "dvs_weights_search_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    root_ = tmpl;
    for (const char* d : {"bin", "share/dvs", "installed", "source", "env"})
      fs::create_directories(root_ / d);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  fs::path touch(const fs::path& rel) {
    const fs::path p = root_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << "x";
    return p;
  }
  WeightsSearch all_places() const {
    WeightsSearch s;
    s.executable_dir = root_ / "bin";
    s.installed_dir = root_ / "installed";
    s.source_dir = root_ / "source";
    return s;
  }
  fs::path root_;
};

TEST_F(ScratchTree, EachPlaceWinsOverEveryLaterOne) {
  WeightsSearch s = all_places();
  EXPECT_TRUE(search_weights(s).found.empty());
  const fs::path source = touch("source/dvs_default.dvsw");
  EXPECT_EQ(search_weights(s).found, source);
  const fs::path installed = touch("installed/dvs_default.dvsw");
  EXPECT_EQ(search_weights(s).found, installed);
  const fs::path own_dir = touch("bin/dvs_default.dvsw");
  EXPECT_EQ(search_weights(s).found, own_dir);
  const fs::path beside = touch("share/dvs/dvs_default.dvsw");
  const WeightsLookup b = search_weights(s);
  EXPECT_TRUE(fs::equivalent(b.found, beside));
  EXPECT_EQ(b.origin, "beside the executable");
  const fs::path env = touch("env/mine.dvsw");
  s.env_value = env.string();
  EXPECT_EQ(search_weights(s).found, env);
  s.env_value = (root_ / "env").string();  // a folder: its only .dvsw
  EXPECT_EQ(search_weights(s).found, env);
  const fs::path given = touch("given.dvsw");
  s.explicit_file = given;
  const WeightsLookup g = search_weights(s);
  EXPECT_EQ(g.found, given);
  EXPECT_EQ(g.origin, "--weights");
}

TEST_F(ScratchTree, NothingFoundListsEveryPlaceTried) {
  touch("installed/a.dvsw");
  touch("installed/b.dvsw");  // two unnamed files: ambiguous, not picked
  const WeightsLookup r = search_weights(all_places());
  EXPECT_TRUE(r.found.empty());
  ASSERT_EQ(r.tried.size(), 5u);
  EXPECT_NE(r.tried[0].find("DVS_WEIGHTS"), std::string::npos);
  EXPECT_NE(r.tried[1].find((root_ / "share/dvs").string()), std::string::npos);
  EXPECT_NE(r.tried[2].find((root_ / "bin").string()), std::string::npos);
  EXPECT_NE(r.tried[3].find("ambiguous"), std::string::npos);
  EXPECT_NE(r.tried[4].find((root_ / "source").string()), std::string::npos);
  const std::string text = describe_search(r);
  EXPECT_NE(text.find("no weight file found"), std::string::npos);
  EXPECT_NE(text.find(r.tried[4]), std::string::npos);
}

TEST_F(ScratchTree, NamedDefaultBeatsOtherFilesInAFolder) {
  touch("installed/a.dvsw");
  const fs::path d = touch("installed/default.dvsw");
  EXPECT_EQ(weights_in_folder(root_ / "installed", nullptr), d);
  const fs::path dd = touch("installed/dvs_default.dvsw");
  EXPECT_EQ(weights_in_folder(root_ / "installed", nullptr), dd);
}

TEST_F(ScratchTree, AFolderMetTwiceIsTriedOnce) {
  WeightsSearch s = all_places();
  s.installed_dir = root_ / "bin" / ".." / "share" / "dvs";  // an install that was not moved
  EXPECT_EQ(search_weights(s).tried.size(), 4u);
}

TEST_F(ScratchTree, AMissingRequestIsAnErrorNotAFallback) {
  touch("installed/dvs_default.dvsw");
  WeightsSearch s = all_places();
  s.explicit_file = root_ / "nope.dvsw";
  EXPECT_THROW(search_weights(s), std::runtime_error);
  s.explicit_file.clear();
  s.env_value = (root_ / "nope").string();
  EXPECT_THROW(search_weights(s), std::runtime_error);
  s.env_value = (root_ / "source").string();  // a folder without weights
  EXPECT_THROW(search_weights(s), std::runtime_error);
  s.env_value = "";  // set but empty: as if unset
  EXPECT_FALSE(search_weights(s).found.empty());
}

TEST(FindDefaultWeights, BuildTreeProgramFindsTheSourceWeights) {
  // This test binary lives in the build tree, so the source weights/ is one of its places.
  ::unsetenv("DVS_WEIGHTS");
  const WeightsLookup r = find_default_weights(nullptr);
  ASSERT_FALSE(r.found.empty()) << describe_search(r);
  EXPECT_TRUE(fs::equivalent(r.found, fs::path(DVS_SOURCE_DIR) / "weights/dvs_default.dvsw"));
}

TEST(FindDefaultWeights, ExecutableDirFromProcOrArgv0) {
  EXPECT_FALSE(executable_dir(nullptr).empty());  // /proc/self/exe on Linux
}

}  // namespace
}  // namespace dvs::core::model
