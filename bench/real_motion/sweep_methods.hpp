#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dvs/core/smoothing/path_quality.hpp"
#include "dvs/core/training/sequence.hpp"

// The stabilizers the real-motion evaluation compares, run path-only on a loaded recording, and
// the scores of one (clip, method, zoom).
namespace dvs::bench_rm {

// "none" | "eis:TAU_S:LOOKAHEAD_S" | "gaussian:SIGMA_S[:LOOKAHEAD_S]" |
// "learned:LABEL:FILE[:full|sensor|zeroflow[:st=X,warmup=N]]"
struct MethodSpec {
  enum class Kind { kNone, kEis, kGaussian, kLearned } kind = Kind::kNone;
  std::string label;  // as written in the tables
  double tau_s = 0.4, lookahead_s = 0.4, sigma_s = 0.5;
  // Gaussian: < 0 offline (the whole window); >= 0 online with that look-ahead (local linear).
  double gaussian_lookahead_s = -1.0;
  double soft_threshold = -1.0;  // learned: < 0 the file's
  int warmup_steps = -1;         // learned: < 0 the predictor's default
  std::string weights;
  std::string flow_mode =
      "full";  // full: the video's flow; sensor: zero flow code; zeroflow: zero input
};
MethodSpec parse_method(const std::string& text);  // throws std::invalid_argument naming text

struct Clip {
  std::string split, kind, name, folder;  // kind: real | synthetic | parallax
  core::training::TrainSequence seq;
  core::Intrinsics camera;
  std::vector<core::TimeNs> times;               // frames scored: whole model window inside the log
  std::vector<core::Quat> real;                  // real pose at each of those frame centres
  std::optional<std::vector<core::Quat>> truth;  // dvs_synth's intended path there
  std::vector<int> frame_index;                  // index into seq.frame_times / seq.flows
  // With a corrupted gyro (dvs_path_sweep --gyro-corrupt): seq.real and `real` are what the
  // gyro measured (M, what every method sees and the crop limit holds V against), and this is
  // the true pose T at each scored frame; a method's path V is then scored as the camera the
  // viewer sees, V ⊗ M* ⊗ T (training/trainer.cpp, "Gyro corruption"). Empty: the gyro is exact.
  std::vector<core::Quat> true_real;
};

// The method's virtual path before the crop limit (the limit never feeds back into the method's
// state, as in dvs_run's online stabilizer).
std::vector<core::Quat> run_method(const MethodSpec& m, const Clip& clip);

struct Score {
  double zoom = 1.0;
  core::smoothing::PathJitter jitter;
  core::smoothing::CropNeed crop;
  double at_limit = 0.0;       // share of frames held at the crop limit
  double residual_deg = -1.0;  // RMS frame-to-frame rotation against the truth; -1: no truth
};

// Applies dvs_run's crop limit for `zoom` (no limit at zoom 1 or `limit` false) and scores.
Score score_path(const std::vector<core::Quat>& unlimited, const Clip& clip, double zoom);

}  // namespace dvs::bench_rm
