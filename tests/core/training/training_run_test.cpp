// core::training's plan (schedule, checkpoint keys, resume refusals), its run (checkpoint and
// .adam sidecar) and the one recording-to-sequence rule.
#include "dvs/core/training/training_run.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "dvs/core/training/evaluate.hpp"
#include "dvs/core/training/training_sequence.hpp"
#include "tiny_training.hpp"

namespace dvs::core::training {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& suite) {
  const auto dir = fs::temp_directory_path() / ("dvs_" + suite + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(TrainingPlan, HalvesTheRateHalfWayAndCountsStages) {
  TrainingPlan p;
  p.stages = {3, 2, 1};
  p.lr = 1e-3;
  EXPECT_EQ(p.total(), 6u);
  EXPECT_EQ(p.stage_of(2), 1);
  EXPECT_EQ(p.stage_of(3), 2);
  EXPECT_EQ(p.stage_of(5), 3);
  EXPECT_FLOAT_EQ(p.lr_at(2), 1e-3f);
  EXPECT_FLOAT_EQ(p.lr_at(3), 5e-4f);
  const std::vector<ClipRef> pool = {{0, 1}, {0, 6}, {1, 1}, {1, 6}, {1, 11}};
  EXPECT_EQ(p.draw_batch(pool, 4).size(), static_cast<std::size_t>(p.batch));
  const auto a = p.draw_batch(pool, 4), b = p.draw_batch(pool, 4), c = p.draw_batch(pool, 5);
  bool same = true, other = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same = same && a[i].sequence == b[i].sequence && a[i].start == b[i].start;
    other = other || a[i].sequence != c[i].sequence || a[i].start != c[i].start;
  }
  EXPECT_TRUE(same);   // the same update draws the same clips (resumable)
  EXPECT_TRUE(other);  // another update draws others
}

TEST(TrainingPlan, ResumeAdoptsTheCheckpointAndRefusesAnotherGivenValue) {
  TrainingPlan stored;
  stored.stages = {10, 5, 0};
  stored.lr = 3e-4;
  stored.clip_grad = 2.0;
  const auto header = plan_header(stored);
  TrainingPlan p;
  adopt_plan(header, "run.ckpt", {}, p);
  EXPECT_EQ(plan_header(p), header);
  TrainingPlan q;
  q.lr = 0.5;
  try {
    adopt_plan(header, "run.ckpt", {{"train.lr", "--lr"}}, q);
    FAIL() << "another --lr was adopted";
  } catch (const PlanConflict& e) {
    EXPECT_NE(
        std::string(e.what()).find("--lr 0.5 differs from the checkpoint's 0.0003 (run.ckpt)"),
        std::string::npos)
        << e.what();
  }
  auto bad = header;
  bad["train.stages"] = "10,x,0";
  EXPECT_THROW(adopt_plan(bad, "run.ckpt", {}, q), std::runtime_error);
}

// Two updates, a checkpoint, a resumed run of two more: the same weights and Adam moments as four
// updates in one run.
TEST(TrainingRun, AResumedRunContinuesExactly) {
  const auto dir = scratch("training_run_resume");
  std::vector<TrainSequence> data = tiny::data(false);
  model::ModelOptions mo;
  mo.use_flow = false;
  TrainingPlan plan;
  plan.stages = {2, 2, 0};
  plan.batch = 2;
  plan.clip = 10;
  plan.threads = 1;
  plan.lr = 2e-3;
  const auto config = tiny::config();
  {
    TrainingRun whole(config, mo, plan, &data);
    whole.run(-1, {(dir / "whole.ckpt").string(), 100, Overwrite::kYes, {}},
              [](const UpdateReport&) {});
  }
  {
    TrainingRun first(config, mo, plan, &data);
    EXPECT_EQ(first.run(2, {(dir / "part.ckpt").string(), 100, Overwrite::kYes, {}},
                        [](const UpdateReport&) {}),
              2u);
  }
  TrainingRun second(config, mo, plan, &data);
  ASSERT_TRUE(second.resume(engine::io::load_weights((dir / "part.ckpt").string()),
                            (dir / "part.ckpt").string()));
  EXPECT_EQ(second.next_update(), 2u);
  std::vector<std::uint64_t> seen;
  second.run(-1, {(dir / "part.ckpt").string(), 100, Overwrite::kYes, {}},
             [&](const UpdateReport& r) { seen.push_back(r.update); });
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(bytes_of(dir / "part.ckpt"), bytes_of(dir / "whole.ckpt"));
  EXPECT_EQ(bytes_of(dir / "part.ckpt.adam"), bytes_of(dir / "whole.ckpt.adam"));
  fs::remove_all(dir);
}

// One rule for every format: the longest gyro stretch without a gap, the frames inside it, the
// flows cut to them with the first pair emptied.
TEST(TrainingSequence, KeepsTheLongestGapFreeStretchAndItsFrames) {
  Recording rec;
  for (TimeNs t = 0; t <= 3'000'000'000; t += 5'000'000) {
    if (t < 400'000'000 || t > 600'000'000) {  // a 200 ms gap
      rec.log.gyro.push_back({t, Eigen::Vector3d(0.1, 0.0, 0.0)});
    }
  }
  std::vector<std::vector<float>> flows;
  for (TimeNs t = 0; t < 3'000'000'000; t += 100'000'000) {
    rec.log.frames.push_back({t, 0, 10'000'000});
    flows.push_back(std::vector<float>(4, static_cast<float>(flows.size())));
  }
  rec.log.intrinsics = Intrinsics{500.0, 500.0, 320.0, 240.0, 640, 480};
  const TrainSequence seq = training_sequence(rec, {"gappy"}, flows);
  EXPECT_GE(seq.real.front_time(), 600'000'000);
  ASSERT_FALSE(seq.frame_times.empty());
  EXPECT_EQ(seq.frame_times.front(), 605'000'000);  // frame 6, the first centre on the stretch
  EXPECT_EQ(seq.frame_times.size(), 24u);           // frames 6..29
  ASSERT_EQ(seq.flows.size(), seq.frame_times.size());
  EXPECT_TRUE(seq.flows.front().empty());
  EXPECT_EQ(seq.flows[1].front(), 7.0f);
  EXPECT_EQ(seq.readout_ns, 10'000'000);
  rec.log.gyro.clear();
  EXPECT_THROW(training_sequence(rec, {"empty"}), std::runtime_error);
}

// The evaluation scores only frames whose whole input window the track holds (a Gaussian base
// widens it), with the library's path metrics, one row per method.
TEST(Evaluation, ScoresTheFramesTheModelsWindowCovers) {
  const auto dir = scratch("evaluation_window");
  const std::vector<TrainSequence> data = tiny::data(false);
  model::ModelOptions mo;
  mo.use_flow = false;
  mo.base = model::ModelOptions::GaussianBase{200'000'000, 500'000'000};
  engine::nn::Network net(tiny::config());
  net.init(3);
  const std::string weights = (dir / "base.dvsw").string();
  engine::io::save_weights(weights, engine::io::network_weights(net, model::model_header(mo)));
  std::ostringstream table;
  evaluate_model(weights, evaluation_inputs(data, {}), std::nullopt, table);
  const TrainSequence& seq = data[0];
  std::size_t covered = 0;
  for (const TimeNs t : seq.frame_times) {
    covered += model::window_covered(model::input_window(mo), t, seq.real.front_time(),
                                     seq.real.back_time());
  }
  ASSERT_GT(covered, 3u);
  ASSERT_LT(covered, seq.frame_times.size());  // the base leaves frames out at both ends
  const std::string row = "| " + seq.name + " | learned | " + std::to_string(covered) + " | ";
  EXPECT_NE(table.str().find(row), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("jitter RMS (px)"), std::string::npos);
  EXPECT_NE(table.str().find("| - |"), std::string::npos);  // no truth
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::core::training
