#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "dvs/video/gyro_stabilize.hpp"
#include "dvs/video/path_metrics.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_metrics.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

cv::Mat scene() {
  const cv::Mat img =
      cv::imread(std::string(DVS_SOURCE_DIR) + "/tests/data/video/scene_800x600.jpg");
  if (img.empty()) {
    throw std::runtime_error("missing fixture tests/data/video/scene_800x600.jpg");
  }
  return img;
}

synth::SynthOptions small_clip(const std::string& profile) {
  synth::SynthOptions o;
  o.profile = profile;
  o.seed = 7;
  o.width = 320;
  o.height = 180;
  o.fps = 15.0;
  o.duration_s = 4.0;  // 60 frames: the lowest 5 bins reach 1.25 Hz, below every shake band
  o.readout_ms = 20.0;
  return o;
}

EvalOptions small_eval() {
  EvalOptions e;
  e.work_width = 320;
  e.matcher.max_features = 400;
  return e;
}

std::filesystem::path render_clip(synth::SynthClip& clip, const std::filesystem::path& path) {
  VideoWriter w(path, {clip.options().width, clip.options().height}, clip.options().fps);
  cv::Mat f;
  for (int k = 0; k < clip.frame_count(); ++k) {
    clip.render(k, f);
    w.write(f);
  }
  w.close();
  return path;
}

class MetricsOnClips : public ::testing::TestWithParam<std::string> {};

TEST_P(MetricsOnClips, UnstabilizedRanksBelowTheOfflineBaseline) {
  const auto dir = testing::scratch("clip_" + GetParam());
  synth::SynthClip clip(small_clip(GetParam()), scene());
  const auto input = render_clip(clip, dir / "input.mp4");
  GyroStabilizeOptions so;
  so.method = GyroBaseline::kGaussian;
  so.zoom = 1.25;  // margin enough for the running profile's shake
  const auto stab = stabilize_with_baseline(input, clip.log(), dir / "gaussian.mp4", so);
  ASSERT_EQ(stab.frames, clip.frame_count());

  // The unstabilized clip scored as its own output, from the decoded frames.
  SequenceEvaluator unstab_eval(small_eval());
  {
    VideoReader r(input);
    cv::Mat f;
    while (r.read(f)) {
      unstab_eval.add(f, f);
    }
  }
  const EvalResult unstabilized = unstab_eval.finish();
  const EvalResult offline = evaluate_videos(input, dir / "gaussian.mp4", small_eval());
  EXPECT_EQ(unstabilized.frames_failed, 0);
  EXPECT_LE(offline.frames_failed, 2);
  EXPECT_LT(unstabilized.stability.combined, offline.stability.combined)
      << "unstabilized " << unstabilized.stability.combined << " offline "
      << offline.stability.combined;
  std::printf("%-8s stability unstabilized %.3f offline %.3f | distortion %.3f fov %.3f\n",
              GetParam().c_str(), unstabilized.stability.combined, offline.stability.combined,
              offline.distortion_min, offline.fov_ratio);
  // Against the truth too: the real camera carries the whole shake.
  PathResidualOptions po;
  po.focal_px = clip.intrinsics().fx;
  const auto truth = clip.intended_path();
  const PathResidual real = path_residual(stab.real_path, truth, po);
  const PathResidual virt = path_residual(stab.virtual_path, truth, po);
  EXPECT_LT(virt.hf_rms_deg, 0.5 * real.hf_rms_deg)
      << "real " << real.hf_rms_deg << " virtual " << virt.hf_rms_deg;
  // The unstabilized video is the real camera's view, so the ideal-view score of the real path
  // is what feature matching measured on it, up to the matcher's error and rolling shutter.
  const StabilityScore ideal = path_stability(stab.real_path, clip.intrinsics().fx,
                                              clip.options().width, clip.options().height);
  std::printf("%-8s unstabilized stability measured %.3f / %.3f, ideal %.3f / %.3f\n",
              GetParam().c_str(), unstabilized.stability.translation,
              unstabilized.stability.rotation, ideal.translation, ideal.rotation);
  EXPECT_NEAR(unstabilized.stability.translation, ideal.translation, 0.1);
  // The crop is what the homography sees: about 1 / zoom of the field of view.
  EXPECT_NEAR(offline.fov_ratio, 1.0 / so.zoom, 0.05);
  EXPECT_NEAR(unstabilized.distortion_min, 1.0, 1e-3);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(EveryProfile, MetricsOnClips,
                         ::testing::Values("still", "walking", "running", "panning", "driving"));

TEST(MetricsOnClips, RandomShearScoresWorseOnDistortion) {
  synth::SynthOptions o = small_clip("walking");
  o.duration_s = 1.0;
  synth::SynthClip clip(o, scene());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> shear(-0.12, 0.12);
  SequenceEvaluator clean(small_eval()), sheared(small_eval());
  cv::Mat f, g;
  for (int k = 0; k < clip.frame_count(); ++k) {
    clip.render(k, f);
    const double s = shear(rng);
    const cv::Matx23d m(1.0, s, -s * 90.0, 0.0, 1.0, 0.0);
    cv::warpAffine(f, g, m, f.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    clean.add(f, f);
    sheared.add(f, g);
  }
  const EvalResult a = clean.finish();
  const EvalResult b = sheared.finish();
  EXPECT_EQ(b.frames_failed, 0);
  EXPECT_LT(b.distortion_mean, a.distortion_mean - 0.02);
  EXPECT_LT(b.distortion_min, a.distortion_min - 0.05);
}

}  // namespace
}  // namespace dvs::video
