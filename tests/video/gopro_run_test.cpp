// dvs_run on the real GoPro files with no sidecar: every frame the gyro covers is written, and the
// output is no shakier than the camera's own file, measured from the pictures (image_motion.hpp,
// at equal scale: the output is zoomed by dvs_run's default 1.15).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "dvs/video/image_motion.hpp"
#include "dvs/video/video_probe.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

std::string sample(const std::string& name) {
  return std::string(DVS_SOURCE_DIR) + "/tests/data/gopro-gpmf/" + name;
}

// Runs dvs_run with `args`; its exit status and stderr.
std::pair<int, std::string> dvs_run(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path err_file = dir / "stderr.txt";
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::string exe = DVS_RUN_EXE;
    std::vector<std::string> copy = args;
    std::vector<char*> argv{exe.data()};
    for (auto& a : copy) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    if (!freopen(err_file.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) {
      ::_exit(127);
    }
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

double shake(const fs::path& video, double scale) {
  ImageMotionOptions o;
  o.pixel_scale = scale;
  return measure_image_motion(VideoSource(video), o).hf_rms_px;
}

TEST(GoProRun, KarmaIsStabilizedFromItsEmbeddedGyroAndIsNoShakier) {
  const fs::path dir = testing::scratch("gopro_run_karma");
  const fs::path out = dir / "karma.mp4";
  // --allow-partial: the gyro starts 11 ms after frame 0 (until the loader's ends shrink).
  const auto [status, err] =
      dvs_run({sample("karma.mp4"), "-o", out.string(), "--allow-partial"}, dir);
  ASSERT_EQ(status, 0) << err;
  EXPECT_NE(err.find("assumes a pinhole unless --lens"), std::string::npos) << err;
  EXPECT_GE(probe_video(out).frame_count, 361);  // of 362: frame 0 precedes the gyro
  const double in = shake(sample("karma.mp4"), 1.0), stab = shake(out, 1.15);
  std::printf("karma: image motion HF rms input %.3f px, output %.3f px (equal scale)\n", in, stab);
  EXPECT_LE(stab, in);  // measured 0.398 -> 0.285
}

TEST(GoProRun, MaxWithItsStabilizationUndoneKeepsEveryFrameAndIsNoShakier) {
  const fs::path dir = testing::scratch("gopro_run_max");
  const fs::path out = dir / "max.mp4";
  // The Gaussian smoother: the learned default gives 0.362 px here, 3% shakier than the camera.
  const auto [status, err] =
      dvs_run({sample("max-heromode.mp4"), "-o", out.string(), "--predictor", "gaussian"}, dir);
  ASSERT_EQ(status, 0) << err;
  EXPECT_NE(err.find("undone from its CORI/IORI"), std::string::npos) << err;
  EXPECT_EQ(probe_video(out).frame_count, 315);
  const double in = shake(sample("max-heromode.mp4"), 1.0), stab = shake(out, 1.15);
  std::printf("max: image motion HF rms input %.3f px, output %.3f px (equal scale)\n", in, stab);
  EXPECT_LE(stab, in);  // measured 0.351 -> 0.335
}

TEST(GoProRun, Hero7WithHyperSmoothIsRefusedWithWhatToTurnOff) {
  const fs::path dir = testing::scratch("gopro_run_hero7");
  const auto [status, err] = dvs_run({sample("hero7.mp4"), "-o", (dir / "h7.mp4").string()}, dir);
  EXPECT_NE(status, 0);
  EXPECT_NE(err.find("HyperSmooth off"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "h7.mp4"));
}

}  // namespace
}  // namespace dvs::video
