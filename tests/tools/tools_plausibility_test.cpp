// Issue 32, items 2 and 4, each case run through the real tools as a user runs them: every number
// that describes no camera (the "garbage out, exit 0" list) is refused before any work with a
// message naming where it came from, the value and the limit; dvs_sync and --time-offset-ms auto
// write or apply nothing they did not measure (the "guesses written as results" list).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tool_process.hpp"

namespace dvs::tools::testing {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// The 3 s walking clip at 320x180, 30 fps (dvs_synth): DIR/walk/walk.mp4 and walk.gcsv.
fs::path walk_clip(const fs::path& dir) {
  const ToolRun r = run_tool(DVS_SYNTH_EXE,
                             {"--out", dir.string(), "--name", "walk", "--width", "320", "--height",
                              "180", "--duration", "3"},
                             dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return dir / "walk";
}

// `gcsv`'s header kept, every data row passed through `row` (its fields split at commas).
std::string rewrite_gcsv(const fs::path& gcsv,
                         const std::function<void(std::vector<std::string>&)>& row) {
  std::ifstream in(gcsv);
  std::string line, out;
  bool header = true;
  while (std::getline(in, line)) {
    if (!header) {
      std::vector<std::string> f;
      std::stringstream s(line);
      for (std::string x; std::getline(s, x, ',');) {
        f.push_back(x);
      }
      row(f);
      line.clear();
      for (std::size_t i = 0; i < f.size(); ++i) {
        line += (i ? "," : "") + f[i];
      }
    }
    header = header && line.rfind("t,", 0) != 0;
    out += line + "\n";
  }
  return out;
}

std::string with_header_line(const fs::path& gcsv, const std::string& key,
                             const std::string& line) {
  std::string text = slurp(gcsv);
  const std::size_t at = text.find("\n" + key + ",");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + line + text.substr(end);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A gyro log of white noise only (seeded), 400 Hz over -1 .. 4 s, the accelerometer at rest.
std::string noise_gcsv(double sigma_rad_s, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma_rad_s);
  std::string s =
      "GYROFLOW IMU LOG\nversion,1.3\nid,noise\norientation,yxz\ntscale,0.000000001\ngscale,"
      "1\nascale,1\nframe_readout_time,25\nframe_readout_direction,0\nt,gx,gy,gz,ax,ay,az\n";
  for (int i = -400; i <= 1600; ++i) {
    s += std::to_string(static_cast<long long>(i) * 2'500'000) + "," + num(n(rng)) + "," +
         num(n(rng)) + "," + num(n(rng)) + ",0,-1,0\n";
  }
  return s;
}

// dvs_run refused `args` before any work: exit 1 or 2, every needle in the message, no output.
void expect_refused(const fs::path& dir, const fs::path& video, std::vector<std::string> args,
                    const std::vector<std::string>& needles) {
  const fs::path out = dir / "refused.mp4";
  fs::remove(out);  // left by a run that was not refused: each case on its own
  std::vector<std::string> all{video.string(), "-o",   out.string(),
                               "--predictor",  "none", "--quiet"};
  all.insert(all.end(), args.begin(), args.end());
  const ToolRun r = run_tool(DVS_RUN_EXE, all, dir);
  EXPECT_TRUE(r.status == 1 || r.status == 2) << joined(all) << "\n" << r.err;
  for (const std::string& n : needles) {
    EXPECT_TRUE(has(r.err, n)) << joined(all) << "\nmissing '" << n << "' in\n" << r.err;
  }
  EXPECT_FALSE(has(r.err, " frames in ")) << r.err;  // the summary of a finished run
  EXPECT_FALSE(fs::exists(out)) << joined(all);
}

ToolRun run_ok(const fs::path& dir, const fs::path& video, std::vector<std::string> args) {
  std::vector<std::string> all{video.string(), "-o",           (dir / "ok.mp4").string(),
                               "-y",           "--predictor",  "none",
                               "--quiet",      "--max-frames", "3"};
  all.insert(all.end(), args.begin(), args.end());
  const ToolRun r = run_tool(DVS_RUN_EXE, all, dir);
  EXPECT_EQ(r.status, 0) << joined(all) << "\n" << r.err;
  return r;
}

// --- Garbage out, exit 0: numbers never checked against the video ------------------------------

TEST(PlausibilityCalibration, FocalPrincipalPointReadoutAndAspectAgainstTheVideo) {
  const fs::path dir = scratch_dir();
  const fs::path clip = walk_clip(dir);
  const fs::path video = clip / "walk.mp4";
  const fs::path cal = dir / "c.calib.txt";
  const auto calibration = [&](const std::string& line) {
    write_text(cal, "dvs-calibration,1\n" + line + "\n");
    return std::vector<std::string>{"--calibration", cal.string()};
  };
  // fx = 1e-9 and 9999999 on the 320-px video: 180 deg and 0.002 deg.
  expect_refused(dir, video, calibration("intrinsics,1e-9,1e-9,160,90,320,180"),
                 {"c.calib.txt", "focal length of 1e-09 px", "1 to 179 deg"});
  expect_refused(dir, video, calibration("intrinsics,9999999,9999999,160,90,320,180"),
                 {"c.calib.txt", "focal length of 1e+07 px", "0.00183", "1 to 179 deg"});
  for (const char* c : {"1e300", "-1e300"}) {
    expect_refused(dir, video, calibration("intrinsics,250,250," + std::string(c) + ",90,320,180"),
                   {"c.calib.txt", "principal point", "inside the 320x180 frame"});
    expect_refused(dir, video, calibration("intrinsics,250,250,160," + std::string(c) + ",320,180"),
                   {"c.calib.txt", "principal point", "inside the 320x180 frame"});
  }
  // 500 ms of readout at 30 fps.
  expect_refused(dir, video, calibration("readout_ns,500000000"),
                 {"c.calib.txt: readout_ns", "500 ms", "33.3333 ms apart", "one frame period"});
  // A 4:3 calibration on the 16:9 video is not stretched to fit.
  expect_refused(dir, video, calibration("intrinsics,250,250,160,120,320,240"),
                 {"c.calib.txt", "320x240", "320x180", "same aspect ratio"});
  // The same numbers in range pass, and so does a calibration of another size, same aspect.
  run_ok(dir, video, calibration("intrinsics,250,250,160,90,320,180\nreadout_ns,33333333"));
  run_ok(dir, video, calibration("intrinsics,500,500,320,180,640,360"));
  fs::remove_all(dir);
}

TEST(PlausibilityOptions, FocalAndFieldOfViewFollowTheVideo) {
  const fs::path dir = scratch_dir();
  const fs::path video = walk_clip(dir) / "walk.mp4";
  expect_refused(dir, video, {"--focal", "1e6"},
                 {"--focal", "1e+06 px", "320-px-wide", "1 to 179 deg"});
  expect_refused(dir, video, {"--focal", "1"}, {"--focal", "1 px", "179.28", "1 to 179 deg"});
  expect_refused(dir, video, {"--camera-fov-deg", "179.5"}, {"--camera-fov-deg"});
  expect_refused(dir, video, {"--camera-fov-deg", "0.5"}, {"--camera-fov-deg"});
  expect_refused(dir, video, {"--readout-ms", "40"}, {"--readout-ms", "40 ms", "one frame period"});
  run_ok(dir, video, {"--focal", "1.4"});  // 179 deg: the edge of the range
  run_ok(dir, video, {"--camera-fov-deg", "179"});
  run_ok(dir, video, {"--readout-ms", "33"});
  // Every tool reads the recording through the same checks.
  const ToolRun sync = run_tool(DVS_SYNC_EXE, {video.string(), "--focal", "1e6"}, dir);
  EXPECT_EQ(sync.status, 1) << sync.err;
  EXPECT_TRUE(has(sync.err, "--focal") && has(sync.err, "1 to 179 deg")) << sync.err;
  const ToolRun eval =
      run_tool(DVS_EVAL_EXE,
               {"--input", video.string(), "--stabilized", video.string(), "--focal", "1e6"}, dir);
  EXPECT_EQ(eval.status, 1) << eval.err;
  EXPECT_TRUE(has(eval.err, "--focal") && has(eval.err, "320-px-wide")) << eval.err;
  fs::remove_all(dir);
}

TEST(PlausibilityGcsv, ReadoutOrientationAndRatesOfTheLog) {
  const fs::path dir = scratch_dir();
  const fs::path clip = walk_clip(dir);
  const fs::path video = clip / "walk.mp4";
  const fs::path gcsv = clip / "walk.gcsv";
  const std::string original = slurp(gcsv);
  write_text(gcsv, with_header_line(gcsv, "frame_readout_time", "frame_readout_time,999"));
  expect_refused(dir, video, {}, {"walk.gcsv: frame_readout_time", "999 ms", "one frame period"});
  write_text(gcsv, original);
  // yxZ is a reflection, refused as the calibration file refuses it.
  write_text(gcsv, with_header_line(gcsv, "orientation", "orientation,yxZ"));
  expect_refused(dir, video, {}, {"walk.gcsv:4", "'yxZ'", "proper rotation", "reflection"});
  write_text(gcsv, original);
  // deg/s with gscale,1: a warning naming the file; rates beyond any gyro's range: refused.
  write_text(gcsv, rewrite_gcsv(gcsv, [](std::vector<std::string>& f) {
               for (int i = 1; i <= 3; ++i) {
                 f[std::size_t(i)] = num(std::stod(f[std::size_t(i)]) * 180.0 / M_PI);
               }
             }));
  const ToolRun degrees = run_ok(dir, video, {});
  EXPECT_TRUE(has(degrees.err, "walk.gcsv: the median gyro rate") &&
              has(degrees.err, "look like deg/s") && has(degrees.err, "gscale"))
      << degrees.err;
  // One sample of 100 rad/s (5730 deg/s): inside the reader's syntax limit, beyond any gyro.
  write_text(gcsv, original);
  write_text(gcsv, rewrite_gcsv(gcsv, [n = 0](std::vector<std::string>& f) mutable {
               if (n++ == 7) {
                 f[1] = "100";
               }
             }));
  expect_refused(dir, video, {},
                 {"walk.gcsv: gyro sample 7 ", "100 rad/s", "4000 deg/s", "gscale"});
  write_text(gcsv, original);
  const ToolRun plain = run_ok(dir, video, {});
  EXPECT_FALSE(has(plain.err, "deg/s")) << plain.err;
  fs::remove_all(dir);
}

// Gyroflow's lens profile fixture (4K 16:9, fisheye) with one value replaced.
std::string lens_profile(const std::string& from, const std::string& to) {
  std::string text = slurp(std::string(DVS_TEST_DATA_DIR) + "/lens/action_cam_wide_4k.json");
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(PlausibilityLens, ProfilesMonotonicOverTheFrame) {
  const fs::path dir = scratch_dir();
  const fs::path video = walk_clip(dir) / "walk.mp4";
  const fs::path lens = dir / "lens.json";
  const auto with = [&](const std::string& from, const std::string& to) {
    write_text(lens, lens_profile(from, to));
    return std::vector<std::string>{"--lens", lens.string()};
  };
  expect_refused(dir, video, with("[[1820.5, 0.0, 1915.2]", "[[1e-9, 0.0, 1915.2]"),
                 {"--lens", "lens.json", "farthest corner", "increase over the whole frame"});
  expect_refused(dir, video, with("[0.052, -0.031", "[1e10, -0.031"),
                 {"--lens", "lens.json", "field through this lens", "at least 1 deg"});
  expect_refused(dir, video, with("[0.052, -0.031", "[-5, -0.031"),
                 {"--lens", "lens.json", "stops growing at theta", "farthest corner"});
  expect_refused(dir, video, with("[[1820.5, 0.0, 1915.2]", "[[1820.5, 0.0, -1e6]"),
                 {"--lens", "lens.json", "principal point", "inside the 320x180 frame"});
  run_ok(dir, video, with("[0.052, -0.031", "[0.052, -0.031"));
  fs::remove_all(dir);
}

// dvs_default.dvsw with one float of its first tensor replaced, and the checksum redone: the
// file is intact, its number is not.
void write_weights_with(const fs::path& out, float value) {
  std::string b = slurp(std::string(DVS_SOURCE_DIR) + "/weights/dvs_default.dvsw");
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  std::size_t at = 20 + u32(16) + 4;  // the first tensor record
  std::uint16_t name = 0;
  std::memcpy(&name, b.data() + at, 2);
  at += 2 + name + 1;
  const auto rank = static_cast<unsigned char>(b[at]);
  at += 1 + 8 * rank;
  std::memcpy(b.data() + at + 4 * 5, &value, 4);
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i + 8 < b.size(); ++i) {
    h ^= static_cast<unsigned char>(b[i]);
    h *= 0x100000001b3ull;
  }
  std::memcpy(b.data() + b.size() - 8, &h, 8);
  write_text(out, b);
}

TEST(PlausibilityWeights, NaNAndHugeValuesRefusedAtLoad) {
  const fs::path dir = scratch_dir();
  const fs::path video = walk_clip(dir) / "walk.mp4";
  const fs::path w = dir / "w.dvsw";
  const auto learned = [&](float v) {
    write_weights_with(w, v);
    const fs::path out = dir / "refused.mp4";
    fs::remove(out);
    return run_tool(DVS_RUN_EXE,
                    {video.string(), "-o", out.string(), "--weights", w.string(), "--quiet",
                     "--max-frames", "3"},
                    dir);
  };
  for (const float v : {std::nanf(""), 1e30f, -INFINITY}) {
    const ToolRun r = learned(v);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(has(r.err, "w.dvsw: tensor 'encoder.conv0.weight' element 5") &&
                has(r.err, "finite weights within +-1000"))
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "refused.mp4"));
  }
  const ToolRun ok = learned(0.25f);  // a trained network's magnitude: the checksum and all pass
  EXPECT_EQ(ok.status, 0) << ok.err;
  fs::remove_all(dir);
}

TEST(PlausibilityHorizonLock, ZoomOneLeavesNoMarginAndIsRefused) {
  const fs::path dir = scratch_dir();
  const fs::path video = walk_clip(dir) / "walk.mp4";
  expect_refused(dir, video, {"--horizon-lock", "45", "--zoom", "1"},
                 {"--horizon-lock", "--zoom 1", "black corners"});
  run_ok(dir, video, {"--horizon-lock", "45", "--zoom", "1.1"});
  run_ok(dir, video, {"--horizon-lock", "45", "--zoom", "1", "--no-crop-limit"});
  fs::remove_all(dir);
}

// --- Guesses written as results ------------------------------------------------------------------

struct SyncClips {
  fs::path walk, still, noise, shifted;
};

// The walking clip; a static scene (dvs_synth rendering a gyro log of zeros); the walking video
// with a noise-only gyro; the walking video with its log 300 ms late (outside a +-200 ms search).
SyncClips sync_clips(const fs::path& dir) {
  SyncClips c;
  const fs::path walk = walk_clip(dir);
  c.walk = walk / "walk.mp4";
  write_text(dir / "zero.gcsv", noise_gcsv(0.0, 1));
  fs::copy_file(c.walk, dir / "zero.mp4");
  const ToolRun r = run_tool(
      DVS_SYNTH_EXE,
      {"--out", dir.string(), "--name", "still", "--gyro-log", (dir / "zero.gcsv").string(),
       "--width", "320", "--height", "180", "--duration", "3"},
      dir);
  EXPECT_EQ(r.status, 0) << r.err;
  c.still = dir / "still" / "still.mp4";
  fs::create_directories(dir / "noise");
  c.noise = dir / "noise" / "clip.mp4";
  fs::copy_file(c.walk, c.noise);
  write_text(dir / "noise" / "clip.gcsv", noise_gcsv(0.003, 2));
  fs::create_directories(dir / "shifted");
  c.shifted = dir / "shifted" / "clip.mp4";
  fs::copy_file(c.walk, c.shifted);
  write_text(dir / "shifted" / "clip.gcsv",
             rewrite_gcsv(walk / "walk.gcsv", [](std::vector<std::string>& f) {
               f[0] = std::to_string(std::stoll(f[0]) + 300'000'000);
             }));
  return c;
}

// dvs_sync with -w and --matches-out: exit 1, the reason, and neither file written.
void expect_no_guess(const fs::path& dir, const fs::path& video,
                     const std::vector<std::string>& extra,
                     const std::vector<std::string>& needles) {
  const fs::path cal = dir / "guess.calib.txt";
  const fs::path matches = dir / "guess.matches.csv";
  std::vector<std::string> args{video.string(), "-w", cal.string(), "--matches-out",
                                matches.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const ToolRun r = run_tool(DVS_SYNC_EXE, args, dir);
  EXPECT_EQ(r.status, 1) << joined(args) << "\n" << r.err;
  EXPECT_TRUE(has(r.err, "not informative")) << r.err;
  for (const std::string& n : needles) {
    EXPECT_TRUE(has(r.err, n)) << joined(args) << "\nmissing '" << n << "' in\n" << r.err;
  }
  EXPECT_TRUE(has(r.err, "nothing written")) << r.err;
  // and no estimate printed as a result (the diagnostics stay)
  EXPECT_FALSE(has(r.out, "result:\n") || has(r.out, "= frame time")) << r.out;
  EXPECT_TRUE(has(r.out, "no result (not informative)") && has(r.out, "median px")) << r.out;
  EXPECT_FALSE(fs::exists(cal)) << joined(args);
  EXPECT_FALSE(fs::exists(matches)) << joined(args);
  // and nothing dvs_run would pick up by itself beside the video
  EXPECT_FALSE(fs::exists(fs::path(video).replace_extension(".calib.txt")));
}

TEST(NoGuessesSync, StaticNoiseAndOutOfRangeOffsetsWriteNothing) {
  const fs::path dir = scratch_dir();
  const SyncClips c = sync_clips(dir);
  expect_no_guess(dir, c.still, {}, {"barely moves", "0.000 px"});
  expect_no_guess(dir, c.noise, {}, {"does not explain the image motion"});
  // The +210 ms kind: the log 300 ms late, searched within +-200 ms (the default) and over
  // frames 20..80.
  expect_no_guess(dir, c.shifted, {"--first", "20", "--last", "80"},
                  {"edge of the search", "+-200 ms"});
  expect_no_guess(dir, c.still, {"-y"}, {"barely moves"});
  // Searched widely enough, the same clip is measured: -300 ms, the true axes, written.
  const fs::path cal = dir / "shifted.calib.txt";
  const ToolRun wide = run_tool(DVS_SYNC_EXE,
                                {c.shifted.string(), "--first", "20", "--last", "80",
                                 "--offset-range-ms", "400", "-w", cal.string()},
                                dir);
  EXPECT_EQ(wide.status, 0) << wide.err;
  EXPECT_TRUE(has(wide.out, "sensor time + -300.0")) << wide.out;
  EXPECT_TRUE(has(slurp(cal), "orientation,yxz")) << slurp(cal);
  fs::remove_all(dir);
}

TEST(NoGuessesSync, InformativeClipsSyncAsBefore) {
  const fs::path dir = scratch_dir();
  const fs::path walk = walk_clip(dir) / "walk.mp4";
  const ToolRun w = run_tool(DVS_SYNC_EXE, {walk.string(), "-w"}, dir);
  EXPECT_EQ(w.status, 0) << w.err;
  EXPECT_TRUE(has(w.out, "axes yxz")) << w.out;
  EXPECT_TRUE(fs::exists(dir / "walk" / "walk.calib.txt"));
  // The real phone sample: the offset, readout and axes of before this gate (-0.259 ms, 29.149
  // ms, yxz), written.
  const fs::path cal = dir / "phone.calib.txt";
  const ToolRun p = run_tool(
      DVS_SYNC_EXE,
      {std::string(DVS_TEST_DATA_DIR) + "/phone-sample/sample.mp4", "-w", cal.string()}, dir);
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(has(p.out, "sensor time + -0.259 ms = frame time; readout 29.149 ms; axes yxz"))
      << p.out;
  EXPECT_TRUE(fs::exists(cal));
  fs::remove_all(dir);
}

TEST(NoGuessesAutoOffset, AppliedOnlyWhenMeasured) {
  const fs::path dir = scratch_dir();
  const SyncClips c = sync_clips(dir);
  // The +214.5 ms case: the log 300 ms late, the auto search within +-200 ms.
  expect_refused(dir, c.shifted, {"--time-offset-ms", "auto"},
                 {"--time-offset-ms auto", "edge of the search", "sensor time +214.",
                  "give --time-offset-ms MS"});
  expect_refused(dir, c.noise, {"--time-offset-ms", "auto"},
                 {"--time-offset-ms auto", "does not explain the image motion"});
  expect_refused(dir, c.still, {"--time-offset-ms", "auto"},
                 {"--time-offset-ms auto", "barely moves"});
  const ToolRun ok = run_ok(dir, c.walk, {"--time-offset-ms", "auto"});
  EXPECT_TRUE(has(ok.err, "time sync: sensor time offset -0.0")) << ok.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::tools::testing
