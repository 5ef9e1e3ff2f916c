#include "dvs/video/training/training_data.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/flo.hpp"
#include "dvs/core/training/flow_cache.hpp"
#include "dvs/core/training/synthetic.hpp"
#include "dvs/core/training/training_sequence.hpp"
#include "dvs/video/training/video_flows.hpp"
#include "dvs/video/video_recording.hpp"

namespace dvs::video::training {

using core::training::flow_cache_path;
using core::training::input_identity;
using core::training::read_flow_cache;
using core::training::write_flow_cache;

using core::training::TrainSequence;

namespace {

void report_warnings(const core::Recording& r) {
  for (const auto& w : r.warnings) {
    std::cerr << "dvs_train: warning: " << w << "\n";
  }
}

VideoFlowOptions video_options(const FlowSettings& flow) {
  VideoFlowOptions o;
  o.w = flow.w;
  o.h = flow.h;
  o.dis_width = flow.dis_width;
  o.preset = flow.preset;
  o.cache_dir = flow.cache_dir;
  o.verbose = flow.verbose;
  o.flow_input_version = flow.flow_input_version;
  return o;
}

std::vector<std::vector<float>> flows_from_video(const std::string& video,
                                                 const core::SensorLog& log,
                                                 const FlowSettings& flow) {
  VideoFlowResult r = video_flow_inputs(video, log, video_options(flow));
  if (flow.stats) {
    (r.cache_hit ? flow.stats->cache_hits : flow.stats->cache_misses) += 1;
    flow.stats->seconds += r.seconds;
  }
  return std::move(r.flows);
}

// The paper folder's flows, one per frame of its log: from flo/ and flo_back/ (file i is the pair
// (frame i, frame i+1), so step i + 1), through the cache; or from its video when it has none.
std::vector<std::vector<float>> paper_flows(const core::Recording& ds, const std::string& folder,
                                            const FlowSettings& flow) {
  if (flow.w <= 0) {
    return {};
  }
  if (ds.flow_forward.empty()) {
    if (flow.from_video && !ds.video_path.empty()) {
      core::SensorLog log = ds.log;
      log.source = folder;
      return flows_from_video(ds.video_path, log, flow);
    }
    return {};
  }
  if (ds.flow_forward.size() != ds.flow_backward.size()) {
    throw std::runtime_error(folder + ": flo/ has " + std::to_string(ds.flow_forward.size()) +
                             " files but flo_back/ has " + std::to_string(ds.flow_backward.size()));
  }
  std::string what = "paper|" + std::to_string(flow.w) + "x" + std::to_string(flow.h);
  for (std::size_t i = 0; i < ds.flow_forward.size(); ++i) {
    what.append("|").append(input_identity(ds.flow_forward[i]));
    what.append("|").append(input_identity(ds.flow_backward[i]));
  }
  const std::string key = core::training::flow_cache_key(flow.flow_input_version, what);
  const std::string cache =
      flow.cache_dir.empty() ? std::string() : flow_cache_path(flow.cache_dir, key);
  if (!cache.empty()) {
    std::string problem;
    if (auto cached = read_flow_cache(cache, key, &problem)) {
      return std::move(*cached);
    }
    if (!problem.empty()) {
      std::cerr << "dvs_train: warning: flow cache " << problem << "; recomputing it\n";
    }
  }
  const std::size_t frames = ds.log.frames.size();
  const std::size_t pairs = std::min(ds.flow_forward.size(), frames - 1);
  std::vector<std::vector<float>> flows(frames);
  for (std::size_t i = 0; i < pairs; ++i) {
    const core::FlowField f = core::read_flo(ds.flow_forward[i]);
    const core::FlowField b = core::read_flo(ds.flow_backward[i]);
    if (f.width != b.width || f.height != b.height) {
      throw std::runtime_error(ds.flow_forward[i] + " and " + ds.flow_backward[i] +
                               " differ in size");
    }
    std::vector<float>& out = flows[i + 1];
    out.resize(static_cast<std::size_t>(4 * flow.w * flow.h));
    core::model::flow_input(f.uv, b.uv, f.width, f.height, flow.w, flow.h, out);
  }
  if (!cache.empty()) {
    write_flow_cache(cache, key, flows);
  }
  return flows;
}

}  // namespace

TrainSequence load_paper_folder(const std::string& folder, const FlowSettings& flow,
                                const RecordingSettings& settings) {
  core::RecordingHints hints = settings.hints;
  hints.format = core::RecordingFormat::kPaperDataset;
  const core::Recording ds = core::open_recording(folder, hints);
  report_warnings(ds);
  TrainSequence seq =
      core::training::training_sequence(ds, {folder}, paper_flows(ds, folder, flow));
  if (!seq.flows.empty()) {
    seq.flow_w = flow.w;
    seq.flow_h = flow.h;
  }
  return seq;
}

TrainSequence load_phone_capture(const std::string& folder, const RecordingSettings& settings) {
  // The capture's axes, clock offset and readout come from its calibration file (dvs_sync
  // writes it); nothing about this capture is written here.
  core::RecordingHints hints = settings.hints;
  hints.format = core::RecordingFormat::kPhoneCapture;
  const core::Recording rec = core::open_recording(folder, hints);
  report_warnings(rec);
  core::training::SequenceOptions o{folder};
  o.every_logged_frame = true;  // sensor-only: every logged frame, not just the images kept
  return core::training::training_sequence(rec, o);
}

TrainSequence load_gcsv(const std::string& path, double fps, const core::Intrinsics& camera,
                        const RecordingSettings& settings) {
  // No video: frames at a fixed rate over the gyro's span, the given camera.
  core::RecordingHints probe = settings.hints;
  probe.video_frame_times_ns = {0};
  probe.video_width = camera.width;
  probe.video_height = camera.height;
  const core::Recording first = core::open_recording(path, probe);
  const core::TimeNs begin = std::max<core::TimeNs>(0, first.log.gyro.front().t_ns);
  const core::TimeNs end = first.log.gyro.back().t_ns;
  core::RecordingHints hints = probe;
  hints.video_frame_times_ns.clear();
  for (core::TimeNs t = begin; t <= end;
       t = begin +
           static_cast<core::TimeNs>(std::llround(hints.video_frame_times_ns.size() * 1e9 / fps))) {
    hints.video_frame_times_ns.push_back(t);
  }
  if (!settings.hints.focal_px && !settings.hints.fov_deg) {
    hints.focal_px = camera.fx;
  }
  const core::Recording rec = core::open_recording(path, hints);
  report_warnings(rec);
  return core::training::training_sequence(rec, {path});
}

std::string video_beside_gcsv(const std::string& gcsv) {
  return core::video_beside(gcsv);
}

TrainSequence load_gcsv_video(const std::string& gcsv, const std::string& video,
                              const FlowSettings& flow, const RecordingSettings& settings) {
  // Read exactly as dvs_run reads it: frames from the video's own timestamps, intrinsics from
  // the options, the calibration or the reference's width / 1.27.
  core::RecordingHints hints = settings.hints;
  hints.sensors = gcsv;
  hints.format = core::RecordingFormat::kGcsv;
  const video::VideoRecording vr = video::open_video_recording(video, hints);
  report_warnings(vr.recording);
  core::SensorLog log = vr.recording.log;
  log.source = gcsv;
  if (log.gyro.empty()) {  // before decoding the video for its flows
    throw std::runtime_error(gcsv + ": no gyro samples");
  }
  std::vector<std::vector<float>> flows;
  if (flow.w > 0 && flow.from_video) {
    flows = flows_from_video(video, log, flow);
  }
  TrainSequence seq = core::training::training_sequence(vr.recording, {gcsv}, std::move(flows));
  if (!seq.flows.empty()) {
    seq.flow_w = flow.w;
    seq.flow_h = flow.h;
  }
  return seq;
}

std::vector<TrainSequence> load_training_data(const TrainingInputs& in, const FlowSettings& flow) {
  const auto settings_of = [&](const std::string& d) {
    RecordingSettings s;
    if (auto it = in.calibration.find(d); it != in.calibration.end()) {
      s.hints.calibration = it->second;
    }
    s.hints.focal_px = in.focal_px;
    return s;
  };
  std::vector<TrainSequence> data;
  for (const auto& d : in.paper) {
    data.push_back(load_paper_folder(d, flow, settings_of(d)));
  }
  for (const auto& d : in.phone) {
    data.push_back(load_phone_capture(d, settings_of(d)));
  }
  for (std::size_t i = 0; i < in.gcsv.size(); ++i) {
    const std::string& given = i < in.gcsv_video.size() ? in.gcsv_video[i] : std::string();
    const std::string video = given.empty() ? video_beside_gcsv(in.gcsv[i]) : given;
    data.push_back(video.empty()
                       ? load_gcsv(in.gcsv[i], in.gcsv_fps, in.gcsv_camera, settings_of(in.gcsv[i]))
                       : load_gcsv_video(in.gcsv[i], video, flow, settings_of(in.gcsv[i])));
  }
  for (int s = 0; s < in.synthetic; ++s) {
    core::training::SyntheticOptions so;
    so.seed = in.synthetic_seed * 1000 + static_cast<std::uint64_t>(s) + 1;
    so.seconds = 12.0;
    if (in.synthetic_flows) {
      so.flow_w = flow.w;
      so.flow_h = flow.h;
    }
    data.push_back(core::training::synthetic_sequence(so));
  }
  return data;
}

}  // namespace dvs::video::training
