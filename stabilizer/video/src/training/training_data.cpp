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
#include "dvs/video/training/video_flows.hpp"
#include "dvs/video/video_recording.hpp"

namespace dvs::video::training {

using core::training::flow_cache_path;
using core::training::input_identity;
using core::training::read_flow_cache;
using core::training::write_flow_cache;

using core::training::TrainSequence;

namespace {

std::vector<core::TimeNs> centres(const std::vector<core::FrameTiming>& frames) {
  std::vector<core::TimeNs> out;
  for (const auto& f : frames) {
    out.push_back(f.centre_ns());
  }
  return out;
}

// One readout for the sequence (model::rotation_flow reads rows by it): the first frame's.
core::TimeNs readout_of(const std::vector<core::FrameTiming>& frames) {
  return frames.empty() ? 0 : frames.front().readout_ns;
}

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

}  // namespace

TrainSequence load_paper_folder(const std::string& folder, const FlowSettings& flow,
                                const RecordingSettings& settings) {
  core::RecordingHints hints = settings.hints;
  hints.format = core::RecordingFormat::kPaperDataset;
  const core::Recording ds = core::open_recording(folder, hints);
  report_warnings(ds);
  TrainSequence seq;
  seq.name = folder;
  seq.real = core::OrientationTrack::from_gyro(ds.log.gyro);
  seq.frame_times = centres(ds.log.frames);
  seq.readout_ns = readout_of(ds.log.frames);
  seq.camera = core::losses::LossCamera::from(*ds.log.intrinsics);
  if (flow.w <= 0) {
    return seq;
  }
  if (ds.flow_forward.empty()) {
    if (flow.from_video && !ds.video_path.empty()) {
      core::SensorLog log = ds.log;
      log.source = folder;
      seq.flows = flows_from_video(ds.video_path, log, flow);
      seq.flow_w = flow.w;
      seq.flow_h = flow.h;
    }
    return seq;
  }
  if (ds.flow_forward.size() != ds.flow_backward.size()) {
    throw std::runtime_error(folder + ": flo/ has " + std::to_string(ds.flow_forward.size()) +
                             " files but flo_back/ has " + std::to_string(ds.flow_backward.size()));
  }
  std::string key = "paper|" + std::to_string(flow.w) + "x" + std::to_string(flow.h);
  for (std::size_t i = 0; i < ds.flow_forward.size(); ++i) {
    key.append("|").append(input_identity(ds.flow_forward[i]));
    key.append("|").append(input_identity(ds.flow_backward[i]));
  }
  const std::string cache =
      flow.cache_dir.empty() ? std::string() : flow_cache_path(flow.cache_dir, key);
  if (!cache.empty()) {
    std::string problem;
    if (auto cached = read_flow_cache(cache, key, &problem)) {
      seq.flows = std::move(*cached);
      seq.flow_w = flow.w;
      seq.flow_h = flow.h;
      return seq;
    }
    if (!problem.empty()) {
      std::cerr << "dvs_train: warning: flow cache " << problem << "; recomputing it\n";
    }
  }
  // flo file i is the pair (frame i, frame i+1): it belongs to step k = i + 1.
  const std::size_t pairs = std::min(ds.flow_forward.size(), seq.frame_times.size() - 1);
  seq.flows.assign(seq.frame_times.size(), {});
  for (std::size_t i = 0; i < pairs; ++i) {
    const core::FlowField f = core::read_flo(ds.flow_forward[i]);
    const core::FlowField b = core::read_flo(ds.flow_backward[i]);
    if (f.width != b.width || f.height != b.height) {
      throw std::runtime_error(ds.flow_forward[i] + " and " + ds.flow_backward[i] +
                               " differ in size");
    }
    std::vector<float>& out = seq.flows[i + 1];
    out.resize(static_cast<std::size_t>(4 * flow.w * flow.h));
    core::model::flow_input(f.uv, b.uv, f.width, f.height, flow.w, flow.h, out);
  }
  seq.flow_w = flow.w;
  seq.flow_h = flow.h;
  if (!cache.empty()) {
    write_flow_cache(cache, key, seq.flows);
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
  core::SensorLog log = rec.log;
  if (!rec.frame_table.empty()) {
    log.frames = rec.frame_table;  // sensor-only: every logged frame, not just the images kept
  }
  // The capture's gyro has gaps (one of 235 ms near its end): train on the longest stretch
  // without a gap over 100 ms, so no clip integrates across a hole.
  const core::Intrinsics camera = *rec.log.intrinsics;
  std::size_t best_begin = 0, best_end = 0, begin = 0;
  for (std::size_t i = 1; i <= log.gyro.size(); ++i) {
    if (i == log.gyro.size() || log.gyro[i].t_ns - log.gyro[i - 1].t_ns > 100'000'000) {
      if (i - begin > best_end - best_begin) {
        best_begin = begin;
        best_end = i;
      }
      begin = i;
    }
  }
  const std::vector<core::GyroSample> gyro(log.gyro.begin() + static_cast<long>(best_begin),
                                           log.gyro.begin() + static_cast<long>(best_end));
  TrainSequence seq;
  seq.name = folder;
  seq.real = core::OrientationTrack::from_gyro(gyro);
  for (const core::TimeNs t : centres(log.frames)) {
    if (!gyro.empty() && t >= gyro.front().t_ns && t <= gyro.back().t_ns) {
      seq.frame_times.push_back(t);
    }
  }
  seq.camera = core::losses::LossCamera::from(camera);
  return seq;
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
  TrainSequence seq;
  seq.name = path;
  seq.real = core::OrientationTrack::from_gyro(rec.log.gyro);
  if (seq.real.empty()) {
    throw std::runtime_error(path + ": no gyro samples");
  }
  for (const core::TimeNs t : centres(rec.log.frames)) {
    if (t >= seq.real.front_time() && t <= seq.real.back_time()) {
      seq.frame_times.push_back(t);
    }
  }
  seq.camera = core::losses::LossCamera::from(*rec.log.intrinsics);
  return seq;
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
  TrainSequence seq;
  seq.name = gcsv;
  seq.real = core::OrientationTrack::from_gyro(log.gyro);
  if (seq.real.empty()) {
    throw std::runtime_error(gcsv + ": no gyro samples");
  }
  seq.camera = core::losses::LossCamera::from(*log.intrinsics);
  std::vector<std::vector<float>> flows;
  if (flow.w > 0 && flow.from_video) {
    flows = flows_from_video(video, log, flow);
  }
  // Keep the contiguous run of frames inside the gyro; flows[k] stays the pair (k-1, k).
  const std::vector<core::TimeNs> all = centres(log.frames);
  seq.readout_ns = readout_of(log.frames);
  std::size_t first = 0, last = all.size();
  while (first < last && all[first] < seq.real.front_time())
    ++first;
  while (last > first && all[last - 1] > seq.real.back_time())
    --last;
  seq.frame_times.assign(all.begin() + static_cast<long>(first),
                         all.begin() + static_cast<long>(last));
  if (!flows.empty()) {
    seq.flows.assign(flows.begin() + static_cast<long>(first),
                     flows.begin() + static_cast<long>(last));
    if (!seq.flows.empty()) {
      seq.flows.front().clear();  // its pair reaches a dropped frame
    }
    seq.flow_w = flow.w;
    seq.flow_h = flow.h;
  }
  return seq;
}

}  // namespace dvs::video::training
