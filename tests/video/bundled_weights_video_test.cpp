// The shipped default weights as dvs_run uses them: the bundled real phone sample read by the
// loader dvs_run uses (open_video_recording: sample.sensors.csv beside the video, its axes), the
// model with its flow input and its own soft threshold and warm-up, through dvs_run's pipeline
// at its default crop; the output's shake is measured from its pictures (tracked corners), so a
// wrong axis convention anywhere between the log and the warp shows as more shake, not less.
// The sample is training data for the whole-split models (weights/README.md), not held out: this
// checks the weights and the conventions, not how well the model generalizes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "dvs/core/online/virtual_pose_predictor.hpp"
#include "dvs/video/image_motion.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/video_recording.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

struct Shake {
  double input_px = 0.0, output_px = 0.0;
};

// Stabilizes the sample with the default weights as dvs_run does and measures both videos.
Shake stabilize_sample() {
  const std::string source = DVS_SOURCE_DIR;
  const VideoRecording vr = open_video_recording(source + "/tests/data/phone-sample/sample.mp4");
  auto predictor =
      core::online::LearnedPredictor::load(source + "/weights/dvs_default.dvsw", false);
  EXPECT_TRUE(predictor->uses_flow());  // dvs_run computes DIS flow for it
  const fs::path dir = testing::scratch("bundled_weights_video");
  const fs::path out = dir / "out.mp4";
  RunOptions ro;  // dvs_run's defaults: zoom 1.15, the crop limit, 12x12 mesh, ultrafast DIS
  ro.threaded = false;
  const RunResult r = run_stabilizer(vr.source, vr.recording.log, out, std::move(predictor), ro);
  EXPECT_EQ(r.frames, 103);
  EXPECT_EQ(r.predictor, "learned");
  ImageMotionOptions in_opt;
  ImageMotionOptions out_opt;
  out_opt.pixel_scale = ro.zoom;  // the output is magnified by the zoom
  Shake s;
  s.input_px = measure_image_motion(vr.source, in_opt).hf_rms_px;
  s.output_px = measure_image_motion(VideoSource(out), out_opt).hf_rms_px;
  fs::remove_all(dir);
  return s;
}

TEST(BundledWeightsAsDvsRunUsesThem, RemoveMostOfTheSamplesShake) {
  const Shake s = stabilize_sample();
  std::printf("bundled sample, high-frequency image motion: input %.3f px, output %.3f px\n",
              s.input_px, s.output_px);
  // Measured: input 1.602 px, output 0.413 px. With the negated gyro (the old core test's
  // reflection axis map) the output shakes more than the input: 3.017 px.
  ASSERT_GT(s.input_px, 0.5);  // the sample is shaky enough to tell
  EXPECT_LT(s.output_px, 0.5 * s.input_px);
}

}  // namespace
}  // namespace dvs::video
