#include "dvs/video/pipeline/stabilize_stage.hpp"

#include <algorithm>
#include <utility>

#include "dvs/video/pipeline/timed_predictor.hpp"

namespace dvs::video::pipeline {

StabilizeStage::StabilizeStage(const core::SensorLog& log, const RunOptions& options,
                               cv::Size frame, LumaFormat luma,
                               std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                               RunResult& result)
    : log_(log),
      result_(result),
      luma_(luma),
      first_frame_(options.first_frame),
      k_(options.first_frame),
      feed_(log, options.accel, frame) {
  const core::online::OnlineOptions oo = online_options(log, options, frame, *predictor);
  const bool use_flow = predictor->uses_flow();
  const int model_w = predictor->flow_width();
  const int model_h = predictor->flow_height();
  stab_.emplace(oo, std::make_unique<TimedPredictor>(std::move(predictor), result.stages.model));
  if (use_flow) {
    flow_est_.emplace(FlowFeatureOptions{model_w, model_h, options.flow_width, options.flow_preset},
                      frame, video_ois_sampler(log, frame));
    flow_in_.resize(flow_est_->input_size());
  }
  feed_early_ns_ = feeds_sensors_early(options) ? stab_->predictor().lookahead_ns() : 0;
}

void StabilizeStage::push(DecodedFrame&& f, const Sink& sink) {
  const core::FrameTiming& timing = log_.frames[static_cast<std::size_t>(k_)];
  std::span<const float> flow;
  if (flow_est_) {
    const auto t0 = Clock::now();
    if (flow_est_->push_luma(f.frame.y, luma_, timing, flow_in_)) {
      flow = flow_in_;
    }
    result_.stages.flow += since(t0);
  }
  // The gyro that has arrived by the end of this frame's readout, or (the default) that and
  // the frame's look-ahead, so that the frame need not wait for it (RunOptions says why).
  feed_.feed_until(timing.t_start_ns + timing.readout_ns + feed_early_ns_, *stab_,
                   [&] { drain(sink); });
  stab_->push_frame(timing, flow);
  waiting_.push_back(std::move(f));
  result_.max_frames_waiting =
      std::max(result_.max_frames_waiting, static_cast<long>(waiting_.size()));
  drain(sink);
  ++k_;
}

void StabilizeStage::finish(const Sink& sink) {
  // The rest of the look-ahead, in steps so that frames leave before the bounded gyro ring
  // would drop their samples (a long log past the last frame would otherwise push them out).
  if (k_ > first_frame_) {
    const core::TimeNs end = log_.frames[static_cast<std::size_t>(k_ - 1)].t_start_ns;
    for (core::TimeNs t = end; feed_.gyro_left() && t <= end + 2'000'000'000; t += 20'000'000) {
      feed_.feed_until(t, *stab_, [&] { drain(sink); });
      drain(sink);
    }
  }
  stab_->finish();
  drain(sink);
}

// pop() runs the predictor (timed by TimedPredictor) and builds the mesh: the rest is mesh time.
std::optional<core::online::FrameOutput> StabilizeStage::timed_pop() {
  const auto t0 = Clock::now();
  const double model_before = result_.stages.model;
  auto r = stab_->pop();
  result_.stages.mesh += since(t0) - (result_.stages.model - model_before);
  return r;
}

void StabilizeStage::drain(const Sink& sink) {
  while (auto r = timed_pop()) {
    const auto t_mesh = Clock::now();
    MeshedFrame job;
    job.x.resize(r->inverse_mesh.size());
    job.y.resize(r->inverse_mesh.size());
    for (std::size_t v = 0; v < r->inverse_mesh.size(); ++v) {
      job.x[v] = static_cast<float>(r->inverse_mesh[v].x);
      job.y[v] = static_cast<float>(r->inverse_mesh[v].y);
    }
    result_.stages.mesh += since(t_mesh);
    result_.mesh_unconverged += r->mesh_unconverged;
    if (r->horizon_strength) {
      ++result_.horizon_frames;
      result_.horizon_min_strength = std::min(result_.horizon_min_strength, *r->horizon_strength);
    }
    result_.missing_lookups += r->missing_lookups;
    result_.frames_without_full_lookahead += r->look_ahead_complete ? 0 : 1;
    result_.real_path.push_back(r->timing.centre_ns(), r->real_pose);
    result_.virtual_path.push_back(r->timing.centre_ns(), r->virtual_pose);
    job.in = std::move(waiting_.front().frame);
    job.pts_ns = waiting_.front().pts_ns;
    waiting_.pop_front();
    sink(std::move(job));
  }
}

}  // namespace dvs::video::pipeline
