// dvs_train's flows from decoded videos: the data loader gives the network exactly the flow input
// that dvs_run's pipeline computes for the same frames (one FlowFeatures, reached through both
// call paths), the flow cache round-trips and misses on a changed setting, and a video whose
// frame count differs from its log is a clear error. Clips are made at test time (160x90).
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/losses/losses.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "dvs/video/training/training_data.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs {
namespace {

namespace fs = std::filesystem;

constexpr int kModelW = 40, kModelH = 24;  // DIS at 160x96 with a working width of 160

struct Rendered {
  std::vector<cv::Mat> frames;
  core::SensorLog log;
};

const Rendered& rendered() {
  static const Rendered r = [] {
    const cv::Mat scene =
        cv::imread(std::string(DVS_SOURCE_DIR) + "/tests/data/video/scene_800x600.jpg");
    if (scene.empty())
      throw std::runtime_error("missing fixture tests/data/video/scene_800x600.jpg");
    video::synth::SynthOptions o;
    o.profile = "walking";
    o.seed = 3;
    o.width = 160;
    o.height = 90;
    o.duration_s = 1.5;
    o.ois = true;
    o.scene_fov_scale = 1.5;
    video::synth::SynthClip clip(o, scene);
    Rendered out;
    cv::Mat f;
    for (int k = 0; k < clip.frame_count(); ++k) {
      clip.render(k, f);
      out.frames.push_back(f.clone());
    }
    out.log = clip.log();
    return out;
  }();
  return r;
}

// A dvs_synth-like folder: paper layout + NAME.mp4 + NAME.gcsv; `video_frames` / `log_frames`
// (-1: all) cut either side to make a mismatch.
fs::path write_folder(const std::string& name, int video_frames = -1, int log_frames = -1) {
  const Rendered& r = rendered();
  const fs::path dir = fs::path(testing::TempDir()) / ("dvs_train_flow_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    video::VideoWriter w(dir / "clip.mp4", {160, 90}, 30.0);
    const int n = video_frames < 0 ? static_cast<int>(r.frames.size()) : video_frames;
    for (int k = 0; k < n; ++k)
      w.write(r.frames[static_cast<std::size_t>(k)]);
    w.close();
  }
  core::SensorLog log = r.log;
  if (log_frames >= 0)
    log.frames.resize(static_cast<std::size_t>(log_frames));
  core::PaperWriteOptions p;
  p.frame_width = 160;
  p.prefix = "clip_";
  core::write_paper_dataset(dir.string(), log, p);
  core::GcsvWriteOptions g;
  g.frame_readout_time_ms = 25.0;
  core::write_gcsv((dir / "clip.gcsv").string(), log, g, log.frames.front().t_start_ns);
  return dir;
}

video::training::FlowSettings settings(const std::string& cache_dir = "") {
  video::training::FlowSettings s;
  s.w = kModelW;
  s.h = kModelH;
  s.dis_width = 160;
  s.cache_dir = cache_dir;
  s.verbose = false;
  return s;
}

// Records the flow input the online stabilizer hands the model for every frame.
class RecordingPredictor final : public core::online::VirtualPosePredictor {
 public:
  explicit RecordingPredictor(std::vector<std::vector<float>>& out) : out_(out) {}
  core::Quat predict(const core::PoseSource&, core::TimeNs, std::span<const float> flow) override {
    out_.emplace_back(flow.begin(), flow.end());
    return core::Quat{0, 0, 0, 1};
  }
  core::TimeNs lookahead_ns() const override { return 0; }
  core::TimeNs history_ns() const override { return 0; }
  bool uses_flow() const override { return true; }
  int flow_width() const override { return kModelW; }
  int flow_height() const override { return kModelH; }
  std::string name() const override { return "recording"; }

 private:
  std::vector<std::vector<float>>& out_;
};

double abs_sum(const std::vector<float>& v) {
  double s = 0;
  for (float x : v)
    s += std::abs(x);
  return s;
}

TEST(TrainFlowFromVideo, LoaderGivesTheFlowInputOfDvsRunsPipeline) {
  const fs::path dir = write_folder("same");
  const core::training::TrainSequence seq =
      video::training::load_paper_folder(dir.string(), settings());
  const std::size_t frames = rendered().frames.size();
  ASSERT_EQ(seq.flows.size(), frames);
  EXPECT_EQ(seq.flow_w, kModelW);
  EXPECT_EQ(seq.flow_h, kModelH);
  EXPECT_FALSE(seq.has_flow(0));
  for (std::size_t k = 1; k < frames; ++k) {
    ASSERT_EQ(seq.flows[k].size(), static_cast<std::size_t>(4 * kModelW * kModelH)) << k;
  }
  EXPECT_GT(abs_sum(seq.flows[10]), 0.0);  // the camera shakes: the flow is not empty

  // dvs_run's pipeline on the same video and log (as dvs_run --paper reads it).
  const core::SensorLog log = core::read_paper_dataset(dir.string()).log;
  ASSERT_FALSE(log.ois.empty());
  std::vector<std::vector<float>> seen;
  video::RunOptions ro;
  ro.flow_width = 160;
  video::run_stabilizer(dir / "clip.mp4", log, dir / "out.mp4",
                        std::make_unique<RecordingPredictor>(seen), ro);
  ASSERT_EQ(seen.size(), frames);
  EXPECT_EQ(abs_sum(seen[0]), 0.0);  // no pair for the first frame: zero flow
  for (std::size_t k = 1; k < frames; ++k) {
    ASSERT_EQ(seen[k], seq.flows[k]) << "frame " << k;
  }

  // The OIS removal is part of it: without it, the inputs differ.
  video::VideoReader reader(dir / "clip.mp4", {video::PixelLayout::kI420, true});
  video::FlowFeatures no_ois({kModelW, kModelH, 160, video::FlowPreset::kUltrafast}, {160, 90}, {});
  std::vector<float> in(no_ois.input_size());
  cv::Mat f;
  int differ = 0;
  for (std::size_t k = 0; reader.read(f); ++k) {
    if (no_ois.push_i420(f, video::luma_format_of(reader), log.frames[k], in) && in != seq.flows[k])
      ++differ;
  }
  EXPECT_GT(differ, static_cast<int>(frames) / 2);
}

TEST(TrainFlowFromVideo, CacheRoundTripsAndAChangedSettingMisses) {
  const fs::path dir = write_folder("cache");
  const fs::path cache = dir / "cache";
  video::training::FlowLoadStats stats;
  video::training::FlowSettings s = settings(cache.string());
  s.stats = &stats;
  const auto first = video::training::load_paper_folder(dir.string(), s);
  EXPECT_EQ(stats.cache_misses, 1);
  EXPECT_EQ(stats.cache_hits, 0);
  const auto second = video::training::load_paper_folder(dir.string(), s);
  EXPECT_EQ(stats.cache_hits, 1);
  EXPECT_EQ(second.flows, first.flows);

  video::training::FlowSettings fast = s;
  fast.preset = "fast";
  const auto other_preset = video::training::load_paper_folder(dir.string(), fast);
  EXPECT_EQ(stats.cache_misses, 2);
  video::training::FlowSettings narrow = s;
  narrow.dis_width = 80;
  const auto other_width = video::training::load_paper_folder(dir.string(), narrow);
  EXPECT_EQ(stats.cache_misses, 3);
  EXPECT_NE(other_width.flows, first.flows);
  video::training::load_paper_folder(dir.string(), s);  // the first entry is still there
  EXPECT_EQ(stats.cache_hits, 2);
  EXPECT_EQ(stats.cache_misses, 3);
  // Flows a build with another flow computation cached are not reused: a miss, recomputed.
  video::training::FlowSettings newer = s;
  newer.flow_input_version = s.flow_input_version + 1;
  const auto recomputed = video::training::load_paper_folder(dir.string(), newer);
  EXPECT_EQ(stats.cache_misses, 4);
  EXPECT_EQ(stats.cache_hits, 2);
  EXPECT_EQ(recomputed.flows, first.flows);  // same code here, so the same flows
}

void expect_count_error(const fs::path& dir, const std::string& video_count,
                        const std::string& log_count) {
  try {
    video::training::load_paper_folder(dir.string(), settings());
    FAIL() << "a frame-count mismatch loaded";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("clip.mp4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("video has " + video_count + " frames"), std::string::npos) << msg;
    EXPECT_NE(msg.find("times " + log_count), std::string::npos) << msg;
    EXPECT_NE(msg.find("mismatched frame count"), std::string::npos) << msg;
  }
}

TEST(TrainFlowFromVideo, FrameCountMismatchIsAClearError) {
  const std::string all = std::to_string(rendered().frames.size());
  expect_count_error(write_folder("short_video", 40), "40", all);
  expect_count_error(write_folder("short_log", -1, 40), "more than 40", "40");
}

TEST(TrainFlowFromVideo, GcsvWithTheVideoBesideItHasFlows) {
  const fs::path dir = write_folder("gcsv");
  const std::string video = video::training::video_beside_gcsv((dir / "clip.gcsv").string());
  EXPECT_EQ(fs::path(video), dir / "clip.mp4");
  const auto seq =
      video::training::load_gcsv_video((dir / "clip.gcsv").string(), video, settings());
  ASSERT_FALSE(seq.frame_times.empty());
  ASSERT_EQ(seq.flows.size(), seq.frame_times.size());
  std::size_t pairs = 0;
  for (std::size_t k = 0; k < seq.flows.size(); ++k)
    pairs += seq.has_flow(k) ? 1 : 0;
  EXPECT_GE(pairs + 1, seq.frame_times.size());
  EXPECT_EQ(video::training::video_beside_gcsv((dir / "none.gcsv").string()), "");
}

// The flows from the video agree with the trainer's flow loss: for a virtual camera held still,
// the loss with them is far below the loss with zero flow (which scores the raw camera motion);
// a sign or axis slip between DIS, flow_input and the loss would make it larger instead.
TEST(TrainFlowFromVideo, FlowsAgreeWithTheFlowLossConvention) {
  const fs::path dir = write_folder("convention");
  const auto seq = video::training::load_paper_folder(dir.string(), settings());
  const std::vector<float> zero(static_cast<std::size_t>(4 * kModelW * kModelH), 0.0f);
  auto q4 = [](const core::Quat& q) {
    const core::Quat c = core::canonical(q);
    return core::losses::Q4{c.x, c.y, c.z, c.w};
  };
  double with_flow = 0.0, without = 0.0;
  for (std::size_t k = 1; k < seq.frame_times.size(); ++k) {
    const core::Quat anchor_conj = core::conjugate(seq.real.at(seq.frame_times[k - 1]).q);
    core::losses::StepPoses poses;
    poses.past = 0;
    poses.real = {q4(seq.real.at(seq.frame_times[k]).q * anchor_conj)};
    core::losses::FlowPair pair;
    pair.w = kModelW;
    pair.h = kModelH;
    pair.r_prev_frame = q4(seq.real.at(seq.frame_times[k - 1]).q * anchor_conj);
    pair.flow = seq.flows[k].data();
    with_flow += core::losses::flow_loss(core::losses::kIdentity, poses, pair, seq.camera, nullptr);
    pair.flow = zero.data();
    without += core::losses::flow_loss(core::losses::kIdentity, poses, pair, seq.camera, nullptr);
  }
  EXPECT_GT(without, 0.0);
  EXPECT_LT(with_flow, 0.3 * without) << with_flow << " vs " << without;
}

}  // namespace
}  // namespace dvs
