// dvs_run's refusals: every output that would replace an input, another output or an existing
// file is refused with exit status 2 before any work, and the input is left byte for byte.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "av_test_clip.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct RunOutcome {
  int status = -1;
  std::string err;
};

RunOutcome dvs_run(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path err_file = dir / "stderr.txt";
  std::fflush(stdout);  // else the child's freopen writes the parent's buffered lines again
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = DVS_RUN_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!freopen(err_file.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout))
      ::_exit(127);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  RunOutcome r;
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  return r;
}

TEST(DvsRunOutputs, RefusalsExitTwoAndLeaveTheInputUnchanged) {
  const auto dir = testing::scratch("dvs_run_refuse");
  const fs::path in = dir / "in.mp4";
  // The refusals come before the input is even opened, so any bytes will do.
  std::string bytes(4096, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(i * 7 + 3);
  std::ofstream(in, std::ios::binary) << bytes;
  fs::create_directories(dir / "sub");
  fs::create_symlink(in, dir / "link.mp4");
  std::ofstream(dir / "old.mp4") << "old output";
  const std::string i = in.string();
  const std::string d = dir.string();
  const std::vector<std::vector<std::string>> cases{
      {i, "-o", i},
      {i, "-o", d + "/sub/../in.mp4"},
      {i, "-o", d + "/link.mp4", "-y"},
      {i, "-o", d + "/out.mp4", "--path-csv", i},
      {i, "-o", d + "/out.mp4", "--side-by-side", i, "-y"},
      {i, "-o", d + "/out.mp4", "--plot", i},
      {i, "-o", d + "/out.mp4", "--side-by-side", d + "/out.mp4"},
      {i, "-o", d + "/out.mp4", "--path-csv", d + "/p.csv", "--plot", d + "/sub/../p.csv"},
      {i, "-o", d + "/old.mp4"},
      {i, "-o", d + "/old.mp4", "-n"},
      {i, "-o", d + "/out.mp4", "--path-csv", d + "/old.mp4"},
  };
  for (const auto& args : cases) {
    std::string line;
    for (const auto& a : args)
      line += a + " ";
    const RunOutcome r = dvs_run(args, dir);
    EXPECT_EQ(r.status, 2) << line << "\n" << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << line << "\n" << r.err;
    EXPECT_EQ(slurp(in), bytes) << line;
    EXPECT_EQ(slurp(dir / "old.mp4"), "old output") << line;
    EXPECT_FALSE(fs::exists(dir / "out.mp4")) << line;
  }
  // Bad outputs name the cause, before the input is opened (it is not even a video here).
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad{
      {{i, "-o", d + "/missing/out.mp4"}, "no such folder"},
      {{i, "-o", d + "/sub"}, "is a folder"},
      {{i, "-o", d + "/out.xyz"}, "unknown video container"},
      {{i, "-o", d + "/out.mp4", "--side-by-side", d + "/sbs.xyz"}, "unknown video container"},
      {{i, "-o", d + "/out.mp4", "--preset", "fastest"}, "unknown libx264 preset 'fastest'"},
      {{i, "-o", d + "/out.mp4", "--codec", "vp9"}, "unknown codec 'vp9'"},
      {{i, "-o", d + "/out.mp4", "--codec", "mp4v", "--pix-fmt", "yuv420p10le"},
       "does not apply to --codec mp4v"},
  };
  for (const auto& [args, cause] : bad) {
    const RunOutcome r = dvs_run(args, dir);
    EXPECT_NE(r.status, 0) << cause;
    EXPECT_NE(r.err.find(cause), std::string::npos) << r.err;
    EXPECT_EQ(slurp(in), bytes);
    EXPECT_FALSE(fs::exists(dir / "out.mp4"));
  }
  fs::remove_all(dir);
}

// A 30-frame 64x48 clip at 30 fps beside its .gcsv, whose gyro (400 Hz, a slow turn) runs
// from `from_ms` to `to_ms`.
fs::path clip_with_gyro(const fs::path& dir, const std::string& name, double from_ms,
                        double to_ms) {
  const fs::path video = dir / (name + ".mp4");
  {
    VideoWriter w(video, {64, 48}, 30.0);
    for (int k = 0; k < 30; ++k) {
      cv::Mat f(48, 64, CV_8UC3);
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
          f.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<unsigned char>(x * 4 + k),
                                            static_cast<unsigned char>(y * 5), 90);
      w.write(f);
    }
    w.close();
  }
  std::ofstream g(dir / (name + ".gcsv"));
  g << "GYROFLOW IMU LOG\nversion,1.3\nid,test\norientation,yxz\ntscale,0.001\ngscale,1\n"
       "frame_readout_time,10\nframe_readout_direction,0\nt,gx,gy,gz\n";
  for (double t = from_ms; t <= to_ms + 1e-9; t += 2.5)
    g << t << ",0.02,0.05,-0.01\n";
  return video;
}

// A gyro log that ends with the video (its last sample at the last frame's last row, 976.7 ms)
// is stabilized at a 1 s look-ahead with every frame; a log that misses frames is refused with
// a message naming exactly those (or, with --allow-partial, stabilizes the others); one that
// misses them all is refused either way.
TEST(DvsRunCoverage, ALogThatEndsWithTheVideoGivesEveryFrame) {
  const auto dir = testing::scratch("dvs_run_coverage");
  const std::vector<std::string> gaussian_1s{"--predictor", "gaussian", "--gaussian-lookahead-ms",
                                             "1000",        "--focal",  "60",
                                             "--quiet",     "-y"};
  const auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), gaussian_1s.begin(), gaussian_1s.end());
    return args;
  };
  const fs::path ends = clip_with_gyro(dir, "ends", 0.0, 29 * 1000.0 / 30 + 10.0);
  const RunOutcome full =
      dvs_run(with({ends.string(), "-o", (dir / "ends_out.mp4").string()}), dir);
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_EQ(read_frame_times_ns(dir / "ends_out.mp4").size(), 30u);
  EXPECT_NE(full.err.find("the look-ahead shrinks to the log over the last 30 frames"),
            std::string::npos)
      << full.err;

  // The gyro stops at 480 ms, before frame 15's slot (500 ms less half a frame interval).
  const fs::path half = clip_with_gyro(dir, "half", 0.0, 480.0);
  const RunOutcome refused =
      dvs_run(with({half.string(), "-o", (dir / "half_out.mp4").string()}), dir);
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(
      refused.err.find("half.gcsv: the gyro (0.0 ms .. 480.0 ms) does not reach frames 15..29 "
                       "of the 30 (it ends 496.7 ms before the last frame's last row); it "
                       "covers frames 0..14 (--allow-partial stabilizes those)"),
      std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(dir / "half_out.mp4"));
  const RunOutcome partial =
      dvs_run(with({half.string(), "-o", (dir / "half_out.mp4").string(), "--allow-partial"}), dir);
  ASSERT_EQ(partial.status, 0) << partial.err;
  EXPECT_EQ(read_frame_times_ns(dir / "half_out.mp4").size(), 15u);

  const fs::path after = clip_with_gyro(dir, "after", 2000.0, 3000.0);
  for (const bool allow : {false, true}) {
    std::vector<std::string> args{after.string(), "-o", (dir / "after_out.mp4").string()};
    if (allow)
      args.push_back("--allow-partial");
    const RunOutcome none = dvs_run(with(args), dir);
    EXPECT_EQ(none.status, 1);
    EXPECT_NE(none.err.find("after.gcsv: the gyro (2000.0 ms .. 3000.0 ms) reaches none of the 30 "
                            "frames\n"),
              std::string::npos)
        << none.err;
    EXPECT_FALSE(fs::exists(dir / "after_out.mp4"));
  }
  fs::remove_all(dir);
}

// A rotated input written to .mkv (FFmpeg 5.1's Matroska muxer stores no display matrix) gets a
// warning naming the container; .mp4 and .mov keep the tag, and an unrotated input needs none.
TEST(DvsRunOutputs, AContainerThatDropsTheRotationTagIsNamed) {
  const auto dir = testing::scratch("dvs_run_rotation");
  const fs::path plain = clip_with_gyro(dir, "plain", 0.0, 1000.0);
  testing::TestClip clip;
  for (int k = 0; k < 30; ++k) {
    clip.frames.push_back(testing::textured_image({64, 48}, 3 + k));
    clip.t_ms.push_back(k * 1000 / 30);
  }
  clip.rotation_deg = 90;
  testing::write_test_clip(dir / "turned.mp4", clip);
  fs::copy_file(dir / "plain.gcsv", dir / "turned.gcsv");
  const std::string warning = "container does not keep the input's rotation tag";
  const auto run = [&](const fs::path& in, const std::string& out) {
    return dvs_run({in.string(), "-o", (dir / out).string(), "--predictor", "none", "--focal", "60",
                    "--quiet"},
                   dir);
  };
  const RunOutcome mkv = run(dir / "turned.mp4", "turned.mkv");
  ASSERT_EQ(mkv.status, 0) << mkv.err;
  EXPECT_NE(mkv.err.find("turned.mkv: the matroska " + warning), std::string::npos) << mkv.err;
  EXPECT_NE(mkv.err.find("use .mp4 or .mov to keep it"), std::string::npos) << mkv.err;
  for (const char* kept : {"turned.mp4.out.mp4", "turned.mov"}) {
    const RunOutcome r = run(dir / "turned.mp4", kept);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find(warning), std::string::npos) << kept << ": " << r.err;
  }
  const RunOutcome unrotated = run(plain, "plain.mkv");
  ASSERT_EQ(unrotated.status, 0) << unrotated.err;
  EXPECT_EQ(unrotated.err.find(warning), std::string::npos) << unrotated.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
