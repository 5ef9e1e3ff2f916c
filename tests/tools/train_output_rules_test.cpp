// dvs_train's outputs, run as a user runs it (issue 32's dvs_train cases): no output replaces a
// training input or another output, no fixed temporary name (w.dvsw.tmp) touches a user's file,
// and an existing model is replaced only with -y.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tool_process.hpp"

namespace dvs::tools::testing {
namespace {

namespace fs = std::filesystem;

// A tiny paper-layout clip (96x64, 10 frames): DIR/clip/clip.mp4, clip_gyro.txt, clip.gcsv, ...
fs::path synth_clip(const fs::path& dir) {
  const ToolRun r = run_tool(DVS_SYNTH_EXE,
                             {"--out", dir.string(), "--name", "clip", "--width", "96", "--height",
                              "64", "--fps", "10", "--duration", "1"},
                             dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return dir / "clip";
}

// A sensor-only model small enough that two updates take a fraction of a second.
std::vector<std::string> tiny(std::vector<std::string> args) {
  for (const char* a : {"--sensor-only", "--lstm-hidden", "8,8", "--fc-hidden", "8", "--batch", "2",
                        "--clip", "10", "--stages", "2,0,0"}) {
    args.emplace_back(a);
  }
  return args;
}

void expect_refused(const std::vector<std::string>& args, const fs::path& dir,
                    const std::string& needle) {
  const ToolRun r = run_tool(DVS_TRAIN_EXE, args, dir);
  EXPECT_EQ(r.status, 2) << joined(args) << "\n" << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << joined(args) << "\n" << r.err;
}

TEST(DvsTrainOutputs, NeverReplaceATrainingInput) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir);
  const std::string paper = clip.string(), w = (dir / "w.dvsw").string();
  const std::vector<std::pair<std::vector<std::string>, fs::path>> cases{
      {{"--paper", paper, "--out", (clip / "clip.mp4").string()}, clip / "clip.mp4"},
      {{"--paper", paper, "--out", w, "--log", (clip / "clip_gyro.txt").string()},
       clip / "clip_gyro.txt"},
      {{"--paper", paper, "--out", w, "--checkpoint", (clip / "clip_frame.txt").string()},
       clip / "clip_frame.txt"},
      {{"--gcsv", (clip / "clip.gcsv").string(), "--out", w, "--plot",
        (clip / "clip.gcsv").string()},
       clip / "clip.gcsv"},
  };
  for (const auto& [args, input] : cases) {
    const std::string before = slurp(input);
    std::vector<std::string> with_y = tiny(args);
    with_y.emplace_back("-y");  // not even with -y
    expect_refused(with_y, dir, "refusing to write");
    EXPECT_EQ(slurp(input), before) << input;
  }
  EXPECT_FALSE(fs::exists(w));
  fs::remove_all(dir);
}

TEST(DvsTrainOutputs, TwoOutputsMayNotShareAFile) {
  const auto dir = scratch_dir();
  const std::string w = (dir / "w.dvsw").string(), same = (dir / "run.out").string();
  expect_refused(tiny({"--synthetic", "1", "--out", w, "--log", same, "--checkpoint", same}), dir,
                 "same file as");
  expect_refused(tiny({"--synthetic", "1", "--out", w, "--plot", w}), dir, "same file as");
  EXPECT_FALSE(fs::exists(w));
  EXPECT_FALSE(fs::exists(same));
  fs::remove_all(dir);
}

TEST(DvsTrainOutputs, NoFixedTemporaryNameTouchesAUsersFile) {
  const auto dir = scratch_dir();
  const std::string w = (dir / "w.dvsw").string();
  for (const char* name : {"w.dvsw.tmp", "w.dvsw.ckpt.tmp", "w.dvsw.ckpt.adam.tmp"}) {
    std::ofstream(dir / name) << "the user's " << name;
  }
  const ToolRun r = run_tool(DVS_TRAIN_EXE, tiny({"--synthetic", "1", "--out", w}), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"w.dvsw.tmp", "w.dvsw.ckpt.tmp", "w.dvsw.ckpt.adam.tmp"}) {
    EXPECT_EQ(slurp(dir / name), std::string("the user's ") + name);
  }
  // Nothing else is left behind: the outputs and the user's files only.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".tool_", 0) != 0) {
      ++files;
      EXPECT_EQ(n.find(".dvs-"), std::string::npos) << "a temporary was left: " << n;
    }
  }
  EXPECT_EQ(files, 8);  // 3 of the user's; w.dvsw, .csv, .png, .ckpt, .ckpt.adam
  fs::remove_all(dir);
}

TEST(DvsTrainOutputs, AnExistingModelIsReplacedOnlyWithY) {
  const auto dir = scratch_dir();
  const std::string w = (dir / "precious.dvsw").string();
  std::ofstream(w) << "precious";
  expect_refused(tiny({"--synthetic", "1", "--out", w}), dir, "give -y");
  expect_refused(tiny({"--synthetic", "1", "--out", w, "-n"}), dir, "precious.dvsw");
  EXPECT_EQ(slurp(w), "precious");
  expect_refused(tiny({"--synthetic", "1", "--out", w, "-y", "-n"}), dir, "contradict");
  const ToolRun r = run_tool(DVS_TRAIN_EXE, tiny({"--synthetic", "1", "--out", w, "-y"}), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(w).substr(0, 4), "DVSW");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::tools::testing
