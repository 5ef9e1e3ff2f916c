// The conventions against a clip dvs did not make (tests/data/oracle-clip, rendered by an
// independent renderer from a real hand-held gyro recording): read through the one recording
// loader as a user's clip with its Gyroflow .gcsv, dvs must recover the true camera path frame by
// frame, and stabilizing must lower the image motion measured from the pictures themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/video/image_motion.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/video_recording.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

const std::string kClip = std::string(DVS_SOURCE_DIR) + "/tests/data/oracle-clip/steady26_walk.mp4";
const std::string kTruth =
    std::string(DVS_SOURCE_DIR) + "/tests/data/oracle-clip/steady26_walk.truth.csv";
constexpr double kFocal = 466.7;  // the clip's README: the log has no intrinsics

// The truth file: per frame, camera -> reference at the middle row, as (w, x, y, z).
std::vector<core::Quat> read_truth() {
  std::ifstream in(kTruth);
  std::vector<core::Quat> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("frame", 0) == 0) {
      continue;
    }
    std::stringstream ss(line);
    std::string f;
    std::vector<double> v;
    while (std::getline(ss, f, ',')) {
      v.push_back(std::stod(f));
    }
    // dvs keeps world -> camera: the conjugate.
    out.push_back(core::Quat{-v[4], -v[5], -v[6], v[3]});
  }
  return out;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

core::RecordingHints hints() {
  core::RecordingHints h;
  h.focal_px = kFocal;
  return h;
}

TEST(OracleClip, LoaderReadsTheGyroflowLogAsGyroflowDoes) {
  const VideoRecording vr = open_video_recording(kClip, hints());
  const core::Recording& r = vr.recording;
  EXPECT_EQ(r.format, core::RecordingFormat::kGcsv);
  ASSERT_EQ(r.log.frames.size(), 180u);
  EXPECT_EQ(r.log.frames[1].t_start_ns - r.log.frames[0].t_start_ns, 33'333'333);
  EXPECT_EQ(r.log.frames[0].readout_ns, 20'000'000);  // frame_readout_time,20.0
  EXPECT_DOUBLE_EQ(r.log.intrinsics->fx, kFocal);

  const auto truth = read_truth();
  ASSERT_EQ(truth.size(), 180u);
  const auto track = core::OrientationTrack::from_gyro(r.log.gyro);
  std::vector<double> err_deg;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    err_deg.push_back(core::angle_between(track.at(r.log.frames[k].centre_ns()).q, truth[k]) *
                      180.0 / M_PI);
  }
  const double worst = *std::max_element(err_deg.begin(), err_deg.end());
  std::printf("[oracle] real path vs truth: median %.2e deg, worst %.2e deg\n", median(err_deg),
              worst);
  EXPECT_LT(median(err_deg), 0.05);  // the bar; the README promises ~1e-5 deg
  EXPECT_LT(worst, 0.05);
}

// The same clip with its log relabelled as another logger would write it: Gyroflow's own axes
// (orientation XYZ: columns up, left, back = (-y, -x, -z) of ours), raw integers with gscale, and
// a docs-style YxZ. The recovered path must not change.
TEST(OracleClip, OtherOrientationStringsWithPermutedColumnsGiveTheSamePath) {
  const VideoRecording reference = open_video_recording(kClip, hints());
  const auto dir = testing::scratch("oracle_relabel");
  const auto ref_track = core::OrientationTrack::from_gyro(reference.recording.log.gyro);
  struct Label {
    const char* orientation;
    int column[3];  // camera axis feeding file column k, as +1-based / -1-based index
  };
  // XYZ: columns = Gyroflow (x up, y left, z back) = camera (-y, -x, -z).
  // YxZ: Gyroflow x = col y, y = -col x, z = col z, so columns = (-g_y, g_x, g_z) =
  //      camera (x, -y, -z).
  const Label labels[] = {{"XYZ", {-2, -1, -3}}, {"YxZ", {1, -2, -3}}};
  for (const Label& l : labels) {
    SCOPED_TRACE(l.orientation);
    std::ifstream in(std::string(DVS_SOURCE_DIR) + "/tests/data/oracle-clip/steady26_walk.gcsv");
    std::ofstream out(dir / "relabelled.gcsv");
    std::string line;
    bool data = false;
    while (std::getline(in, line)) {
      if (line.rfind("orientation,", 0) == 0) {
        out << "orientation," << l.orientation << "\ngscale,0.000001\n";
        continue;
      }
      if (line.rfind("gscale,", 0) == 0) {
        continue;
      }
      if (line.rfind("t,", 0) == 0) {
        out << "t,gx,gy,gz\n";  // accelerometer columns dropped: another logger
        data = true;
        continue;
      }
      if (!data) {
        out << line << "\n";
        continue;
      }
      std::stringstream ss(line);
      std::vector<std::string> f;
      std::string x;
      while (std::getline(ss, x, ',')) {
        f.push_back(x);
      }
      out << f[0];
      for (int c = 0; c < 3; ++c) {
        const int axis = std::abs(l.column[c]) - 1;
        const double v =
            (l.column[c] > 0 ? 1 : -1) * std::stod(f[static_cast<std::size_t>(1 + axis)]);
        out << "," << std::llround(v * 1e6);  // raw integers, as IMUs log them
      }
      out << "\n";
    }
    out.close();
    core::RecordingHints h = hints();
    h.sensors = (dir / "relabelled.gcsv").string();
    const VideoRecording other = open_video_recording(kClip, h);
    const auto track = core::OrientationTrack::from_gyro(other.recording.log.gyro);
    double worst = 0.0;
    for (const auto& f : other.recording.log.frames) {
      worst = std::max(
          worst, core::angle_between(track.at(f.centre_ns()).q, ref_track.at(f.centre_ns()).q));
    }
    // Rates rounded to 1e-6 rad/s: over 6 s that is at most a few 1e-6 rad.
    EXPECT_LT(worst * 180.0 / M_PI, 1e-3);
  }
}

struct Stabilized {
  RunResult run;
  ImageMotion motion;
};

Stabilized stabilize(const VideoRecording& vr,
                     std::unique_ptr<core::online::VirtualPosePredictor> p,
                     const std::string& name) {
  const auto dir = testing::scratch("oracle");
  RunOptions o;
  o.zoom = 1.15;
  Stabilized s;
  s.run = run_stabilizer(vr.source, vr.recording.log, dir / (name + ".mp4"), std::move(p), o);
  ImageMotionOptions mo;
  mo.pixel_scale = o.zoom;  // compare with the input at the input's scale
  s.motion = measure_image_motion(VideoSource(dir / (name + ".mp4")), mo);
  return s;
}

TEST(OracleClip, StabilizingLowersTheImageMotionAndFollowsTheTruePath) {
  const VideoRecording vr = open_video_recording(kClip, hints());
  const ImageMotion input = measure_image_motion(vr.source);
  const Stabilized eis =
      stabilize(vr, std::make_unique<core::online::ExponentialPredictor>(), "eis");

  // The pipeline's own real path is the truth, frame by frame.
  const auto truth = read_truth();
  ASSERT_EQ(eis.run.real_path.size(), truth.size());
  std::vector<double> err_deg;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    err_deg.push_back(core::angle_between(eis.run.real_path.q[k], truth[k]) * 180.0 / M_PI);
  }
  EXPECT_LT(median(err_deg), 0.05);

  // And a wrong sign, as the old convention had it, makes things worse: the test can tell.
  VideoRecording flipped = vr;
  for (auto& g : flipped.recording.log.gyro) {
    g.omega = -g.omega;
  }
  const Stabilized wrong =
      stabilize(flipped, std::make_unique<core::online::ExponentialPredictor>(), "flipped");
  std::printf(
      "[oracle] high-frequency image motion (640 px, input scale): input %.3f px, EIS %.3f px, "
      "sign flipped %.3f px; median per pair %.3f / %.3f / %.3f px\n",
      input.hf_rms_px, eis.motion.hf_rms_px, wrong.motion.hf_rms_px, input.median_px,
      eis.motion.median_px, wrong.motion.median_px);
  EXPECT_EQ(input.failed_pairs, 0);
  EXPECT_EQ(eis.motion.failed_pairs, 0);
  EXPECT_LT(eis.motion.hf_rms_px, 0.5 * input.hf_rms_px);
  EXPECT_GT(wrong.motion.hf_rms_px, input.hf_rms_px);
}

}  // namespace
}  // namespace dvs::video
