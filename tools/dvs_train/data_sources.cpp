#include "data_sources.hpp"

#include <filesystem>
#include <stdexcept>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/sensors/flo.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/video/video_probe.hpp"
#include "flow_cache.hpp"
#include "video_flows.hpp"

namespace dvs::train_tool {

using core::training::TrainSequence;

namespace {

std::vector<core::TimeNs> centres(const std::vector<core::FrameTiming>& frames) {
  std::vector<core::TimeNs> out;
  for (const auto& f : frames) {
    out.push_back(f.centre_ns());
  }
  return out;
}

std::string file_stamp(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto time = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  std::string s = path;
  s.append(":").append(std::to_string(size)).append(":").append(std::to_string(time));
  return s;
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

TrainSequence load_paper_folder(const std::string& folder, const FlowSettings& flow) {
  const core::PaperDataset ds = core::read_paper_dataset(folder);
  TrainSequence seq;
  seq.name = folder;
  seq.real = core::OrientationTrack::from_gyro(ds.log.gyro);
  seq.frame_times = centres(ds.log.frames);
  seq.camera = core::losses::LossCamera::from(
      ds.log.intrinsics.value_or(core::PaperDatasetOptions{}.intrinsics));
  if (flow.w <= 0) {
    return seq;
  }
  if (ds.flow_forward.empty()) {
    if (flow.from_video && !ds.video_path.empty()) {
      core::SensorLog log = ds.log;
      log.intrinsics = log.intrinsics.value_or(core::PaperDatasetOptions{}.intrinsics);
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
    key.append("|").append(file_stamp(ds.flow_forward[i]));
    key.append("|").append(file_stamp(ds.flow_backward[i]));
  }
  const std::string cache =
      flow.cache_dir.empty() ? std::string() : flow_cache_path(flow.cache_dir, key);
  if (!cache.empty()) {
    if (auto cached = read_flow_cache(cache, key)) {
      seq.flows = std::move(*cached);
      seq.flow_w = flow.w;
      seq.flow_h = flow.h;
      return seq;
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

TrainSequence load_phone_capture(const std::string& folder) {
  core::PhoneCaptureOptions o;
  o.axis_map << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  o.gyro_time_offset_ns = 3'140'000;  // gyro time = frame start − 3.14 ms
  // The capture's gyro has gaps (one of 235 ms near its end): read it whole, then train on the
  // longest stretch without a gap over 100 ms, so no clip integrates across a hole.
  o.limits.max_gyro_gap_ns = 10'000'000'000;
  const core::SensorLog log = core::read_phone_capture(folder, o);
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
  seq.camera = core::losses::LossCamera::from(o.intrinsics);
  return seq;
}

TrainSequence load_gcsv(const std::string& path, double fps, const core::Intrinsics& camera) {
  const core::GcsvLog g = core::read_gcsv(path);
  TrainSequence seq;
  seq.name = path;
  seq.real = core::OrientationTrack::from_gyro(g.log.gyro);
  if (seq.real.empty()) {
    throw std::runtime_error(path + ": no gyro samples");
  }
  seq.frame_times =
      core::training::uniform_frame_times(seq.real.front_time(), seq.real.back_time(), fps, 0);
  seq.camera = core::losses::LossCamera::from(camera);
  return seq;
}

std::string video_beside_gcsv(const std::string& gcsv) {
  const std::filesystem::path p(gcsv);
  for (const char* ext : {".mp4", ".MP4", ".mov", ".MOV", ".mkv", ".MKV", ".avi", ".AVI"}) {
    std::filesystem::path v = p;
    v.replace_extension(ext);
    if (std::filesystem::is_regular_file(v)) {
      return v.string();
    }
  }
  return {};
}

TrainSequence load_gcsv_video(const std::string& gcsv, const std::string& video,
                              const FlowSettings& flow) {
  const core::GcsvLog g = core::read_gcsv(gcsv);
  const video::VideoInfo info = video::probe_video(video);
  if (!(info.fps > 0.0) || info.frame_count <= 0) {
    throw std::runtime_error(video + ": reports no frame rate or frame count, which a .gcsv (" +
                             gcsv + ") needs to time its frames");
  }
  core::SensorLog log = g.log;
  log.source = gcsv;
  const auto readout =
      static_cast<core::TimeNs>(std::llround(g.meta.frame_readout_time_ms.value_or(0.0) * 1e6));
  for (long k = 0; k < info.frame_count; ++k) {
    core::FrameTiming f;
    f.t_start_ns = static_cast<core::TimeNs>(std::llround(static_cast<double>(k) * 1e9 / info.fps));
    f.readout_ns = readout;
    log.frames.push_back(f);
  }
  const double focal = info.width / 1.27;
  log.intrinsics =
      core::Intrinsics{focal, focal, info.width / 2.0, info.height / 2.0, info.width, info.height};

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

}  // namespace dvs::train_tool
