#include "dvs/core/training/evaluate.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "dvs/core/model/input_window.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/smoothing/baselines.hpp"
#include "dvs/core/smoothing/path_quality.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core::training {
namespace {

std::vector<core::Quat> read_truth(const std::string& path, const std::vector<core::TimeNs>& t) {
  const core::smoothing::PosePath truth = core::smoothing::read_pose_csv(path);
  std::vector<core::Quat> out;
  for (const core::TimeNs ti : t) {
    out.push_back(truth.at(ti));
  }
  return out;
}

}  // namespace

std::vector<EvalInput> evaluation_inputs(const std::vector<TrainSequence>& data,
                                         const std::vector<std::string>& paper_folders) {
  std::vector<EvalInput> inputs;
  for (std::size_t i = 0; i < data.size(); ++i) {
    EvalInput in;
    in.sequence = &data[i];
    if (i < paper_folders.size()) {
      const auto truth = std::filesystem::path(paper_folders[i]) / "intended_per_frame.csv";
      if (std::filesystem::exists(truth)) {
        in.truth_csv = truth.string();
      }
    }
    inputs.push_back(in);
  }
  return inputs;
}

void evaluate_model(const std::string& weights, const std::vector<EvalInput>& inputs,
                    std::optional<double> soft_threshold, std::ostream& out) {
  out << "| sequence | method | frames | jitter RMS (px) | jitter RMS (deg) | kept FOV | max "
         "deviation (deg) | residual vs truth RMS (deg/frame) |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  for (const EvalInput& in : inputs) {
    const core::training::TrainSequence& seq = *in.sequence;
    std::optional<core::OutputOptions> output;
    if (soft_threshold) {
      output = core::OutputOptions{*soft_threshold};
    }
    core::model::OnlineModel model = core::model::OnlineModel::load(weights, output);
    const core::model::InputWindow window = core::model::input_window(model.options());
    std::vector<core::TimeNs> times;
    for (const core::TimeNs t : seq.frame_times) {
      if (core::model::window_covered(window, t, seq.real.front_time(), seq.real.back_time())) {
        times.push_back(t);
      }
    }
    if (times.size() < 3) {
      throw std::runtime_error(seq.name + ": fewer than 3 frames with a whole pose window");
    }
    std::vector<core::Quat> real, learned;
    std::vector<float> zero_flow, residual;
    if (model.options().use_flow) {
      const auto& c = model.network().config();
      zero_flow.assign(static_cast<std::size_t>(c.in_channels) * c.in_h * c.in_w, 0.0f);
    }
    for (std::size_t k = 0; k < times.size(); ++k) {
      real.push_back(seq.real.at(times[k]).q);
      std::span<const float> flow = zero_flow;
      // Flows are indexed by frame; use them when the sequence has them for this frame.
      for (std::size_t f = 0; model.options().use_flow && f < seq.frame_times.size(); ++f) {
        if (seq.frame_times[f] == times[k] && seq.has_flow(f)) {
          flow = seq.flows[f];
          if (model.options().flow_input == core::model::FlowInputKind::kResidual) {
            const auto& c = model.network().config();
            residual.assign(flow.begin(), flow.end());
            core::model::subtract_rotation_flow(seq.real,
                                                {seq.frame_times[f - 1], seq.frame_times[f],
                                                 seq.readout_ns, seq.camera.intrinsics()},
                                                c.in_w, c.in_h, residual);
            flow = residual;
          }
          break;
        }
      }
      learned.push_back(model.step(seq.real, times[k], flow).virtual_pose);
    }
    const core::smoothing::OrientationFn fn = [&](core::TimeNs t) { return seq.real.at(t).q; };
    const core::smoothing::PosePath exp_path = core::smoothing::causal_exponential_path(fn, times);
    const std::vector<core::Quat>& expo = exp_path.q;
    std::vector<core::Quat> truth;
    if (!in.truth_csv.empty()) {
      truth = read_truth(in.truth_csv, times);
    }
    const core::Intrinsics camera = seq.camera.intrinsics();
    const std::pair<const char*, const std::vector<core::Quat>*> methods[] = {
        {"unstabilized", &real}, {"causal exponential (EIS)", &expo}, {"learned", &learned}};
    for (const auto& [name, poses] : methods) {
      // The library's path metrics (smoothing/path_quality.hpp), as the real-motion bench scores.
      core::smoothing::PosePath path;
      for (std::size_t k = 0; k < times.size(); ++k) {
        path.push_back(times[k], (*poses)[k]);
      }
      const core::smoothing::PathJitter jitter =
          core::smoothing::high_frequency_jitter(path, camera);
      const core::smoothing::CropNeed crop = core::smoothing::crop_needed(real, *poses, camera);
      char figures[160];
      std::snprintf(figures, sizeof figures, "%.4f | %.4f | %.3f | %.3f | ", jitter.rms_px,
                    jitter.rms_deg, crop.fov_kept, crop.max_deviation_deg);
      out << "| " << seq.name << " | " << name << " | " << times.size() << " | " << figures;
      if (!truth.empty()) {
        std::snprintf(figures, sizeof figures, "%.4f |\n",
                      core::smoothing::step_residual_rms_deg(*poses, truth));
        out << figures;
      } else {
        out << "- |\n";
      }
    }
  }
}

}  // namespace dvs::core::training
