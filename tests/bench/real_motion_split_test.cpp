// bench/real_motion's split rule: a recording (a real gyro log, or a profile and its seed) is in
// the train or the val split, never both; dvs_path_sweep refuses the clips before loading them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "split_check.hpp"

namespace dvs::bench_rm {
namespace {

namespace fs = std::filesystem;

class SplitCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dvs_split_check_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A clip folder whose synth.json says what moved its camera, as dvs_synth writes it.
  std::string clip(const std::string& name, const std::string& profile, int seed) {
    const fs::path d = dir_ / name / name;
    fs::create_directories(d);
    std::ofstream(d / "synth.json") << "{\n  \"profile\": \"" << profile
                                    << "\",\n  \"seed\": " << seed << ",\n  \"width\": 640\n}\n";
    return d.string();
  }
  std::string log(const std::string& take) { return "gyro-log:/data/real-gyro/" + take + ".gcsv"; }

  fs::path dir_;
};

// render_clips.sh's layout: real takes split by recording, profiles by seed.
TEST_F(SplitCheck, TheHarnessSplitPasses) {
  const std::vector<SplitClip> clips = {
      {"train", clip("steady_06_s0", log("steady_06"), 1)},
      {"train", clip("steady_06_s1", log("steady_06"), 2)},
      {"train", clip("phone_s0", "gyro-log:/data/phone-capture-20200109/", 40)},
      {"train", clip("walking_1", "walking", 1)},
      {"train", clip("parallax_2", "parallax", 2)},
      {"val", clip("steady_09", log("steady_09"), 101)},
      {"val", clip("walking_101", "walking", 101)},
      {"val", clip("parallax_102", "parallax", 102)},
  };
  EXPECT_NO_THROW(check_split(clips));
  EXPECT_EQ(recording_of(clips[0].folder), "log:steady_06");
  EXPECT_EQ(recording_of(clips[2].folder), "log:phone-capture-20200109");
  EXPECT_EQ(recording_of(clips[4].folder), "profile:walking:2");
}

std::string split_error(const std::vector<SplitClip>& clips) {
  try {
    check_split(clips);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST_F(SplitCheck, AValClipOfATrainRecordingIsRefused) {
  // The same take over another scene and with another noise seed is still the same recording.
  const std::string train = clip("steady_06_s0", log("steady_06"), 1);
  const std::string val = clip("steady_06_chelsea", log("steady_06"), 101);
  const std::string msg = split_error({{"train", train}, {"val", val}});
  EXPECT_NE(msg.find("wrong split"), std::string::npos) << msg;
  EXPECT_NE(msg.find(train), std::string::npos) << msg;
  EXPECT_NE(msg.find(val), std::string::npos) << msg;
  EXPECT_NE(msg.find("log:steady_06"), std::string::npos) << msg;
  // Either order.
  EXPECT_NE(split_error({{"val", val}, {"train", train}}), "");
}

TEST_F(SplitCheck, ParallaxAndWalkingOfOneSeedAreOneRecording) {
  const std::string msg = split_error(
      {{"train", clip("walking_3", "walking", 3)}, {"val", clip("parallax_3", "parallax", 3)}});
  EXPECT_NE(msg.find("profile:walking:3"), std::string::npos) << msg;
  EXPECT_EQ(split_error({{"train", clip("walking_1", "walking", 1)},
                         {"val", clip("walking_101", "walking", 101)},
                         {"val", clip("running_1", "running", 1)}}),
            "");
}

TEST_F(SplitCheck, AFolderThatIsNotADvsSynthClipIsAClearError) {
  const fs::path bare = dir_ / "bare";
  fs::create_directories(bare);
  try {
    check_split({{"train", bare.string()}});
    FAIL() << "a folder without synth.json passed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((bare / "synth.json").string()), std::string::npos)
        << e.what();
  }
  std::ofstream(bare / "synth.json") << "{\"profile\": \"walking\"}";
  EXPECT_THROW(recording_of(bare.string()), std::runtime_error);  // a profile needs its seed
  std::ofstream(bare / "synth.json") << "not json";
  EXPECT_THROW(recording_of(bare.string()), std::runtime_error);
  EXPECT_THROW(check_split({{"test", clip("walking_1", "walking", 1)}}), std::invalid_argument);
}

}  // namespace
}  // namespace dvs::bench_rm
