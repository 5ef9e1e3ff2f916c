#include "dvs/video/training/video_flows.hpp"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "dvs/core/training/flow_cache.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video::training {

using core::training::flow_cache_path;
using core::training::input_identity;
using core::training::read_flow_cache;
using core::training::write_flow_cache;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// FNV-1a over the values that shape the flows besides the video: frame row times and OIS.
class Hasher {
 public:
  template <typename T>
  void add(const T& v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  std::uint64_t value() const { return engine::io::fnv1a64({bytes_.data(), bytes_.size()}); }

 private:
  std::vector<std::uint8_t> bytes_;
};

std::string timing_and_ois_key(const core::SensorLog& log) {
  Hasher frames;
  for (const auto& f : log.frames) {
    frames.add(f.t_start_ns);
    frames.add(f.readout_ns);
  }
  std::string key = "frames:" + std::to_string(log.frames.size()) + ":" +
                    std::to_string(frames.value()) + "|ois:";
  if (log.ois.empty()) {
    return key + "none";
  }
  Hasher ois;
  for (const auto& o : log.ois) {
    ois.add(o.t_ns);
    ois.add(o.ox);
    ois.add(o.oy);
  }
  ois.add(log.intrinsics ? log.intrinsics->width : 0);
  ois.add(log.intrinsics ? log.intrinsics->height : 0);
  return key + std::to_string(log.ois.size()) + ":" + std::to_string(ois.value());
}

std::string count_error(const std::string& video, const core::SensorLog& log, long decoded,
                        bool more) {
  return video + ": the video has " + (more ? "more than " : "") + std::to_string(decoded) +
         " frames, the sensor log" + (log.source.empty() ? "" : " (" + log.source + ")") +
         " times " + std::to_string(log.frames.size()) + " (mismatched frame count)";
}

}  // namespace

VideoFlowResult video_flow_inputs(const std::string& video, const core::SensorLog& log,
                                  const VideoFlowOptions& options) {
  const video::FlowPreset preset = video::parse_flow_preset(options.preset);
  const auto t0 = Clock::now();
  const std::string key = core::training::flow_cache_key(
      options.flow_input_version, "video|" + std::to_string(options.w) + "x" +
                                      std::to_string(options.h) + "|luma|dis:" + options.preset +
                                      ":" + std::to_string(options.dis_width) + "|" +
                                      input_identity(video) + "|" + timing_and_ois_key(log));
  const std::string cache =
      options.cache_dir.empty() ? std::string() : flow_cache_path(options.cache_dir, key);
  VideoFlowResult r;
  if (!cache.empty()) {
    std::string problem;
    if (auto cached = read_flow_cache(cache, key, &problem)) {
      r.flows = std::move(*cached);
      r.cache_hit = true;
      r.seconds = since(t0);
      if (options.verbose) {
        std::cout << "flows: " << video << ": cache hit (" << cache << "), " << r.flows.size()
                  << " frames read in " << r.seconds << " s\n";
      }
      return r;
    }
    if (!problem.empty()) {
      std::cerr << "dvs_train: warning: flow cache " << problem << "; recomputing it\n";
    }
  }
  // The frames as dvs_run decodes them (4:2:0 at the stream's depth), so that the flows are its.
  video::ReadOptions ro;
  ro.layout = video::PixelLayout::kI420;
  ro.keep_depth = true;
  video::VideoReader reader(video, ro);
  const video::LumaFormat luma = video::luma_format_of(reader);
  const cv::Size size(reader.info().width, reader.info().height);
  const video::FlowFeatureOptions fo{options.w, options.h, options.dis_width, preset};
  video::FlowFeatures features(fo, size, video::video_ois_sampler(log, size));
  const long expected = static_cast<long>(log.frames.size());
  r.flows.assign(log.frames.size(), {});
  cv::Mat frame;
  long k = 0;
  auto last_progress = Clock::now();
  for (; reader.read(frame); ++k) {
    if (k >= expected) {
      throw std::runtime_error(count_error(video, log, k, true));
    }
    std::vector<float> in(features.input_size());
    if (features.push_i420(frame, luma, log.frames[static_cast<std::size_t>(k)], in)) {
      r.flows[static_cast<std::size_t>(k)] = std::move(in);
    }
    if (options.verbose && since(last_progress) > 2.0) {
      last_progress = Clock::now();
      const double s = since(t0);
      std::cout << "flows: " << video << ": " << k + 1 << "/" << expected << " frames, "
                << (k + 1) / s << " fps\n"
                << std::flush;
    }
  }
  if (k != expected) {
    throw std::runtime_error(count_error(video, log, k, false));
  }
  r.seconds = since(t0);
  if (options.verbose) {
    const cv::Size dis = features.dis_working_size();
    std::cout << "flows: " << video << ": cache miss, " << (k > 0 ? k - 1 : 0)
              << " pairs computed in " << r.seconds << " s (DIS " << options.preset << " at "
              << dis.width << "x" << dis.height << ", network " << options.w << "x" << options.h
              << (log.ois.empty() ? ", no OIS" : ", OIS removed") << ")"
              << (cache.empty() ? std::string() : ", cached to " + cache) << "\n";
  }
  if (!cache.empty()) {
    write_flow_cache(cache, key, r.flows);
  }
  return r;
}

}  // namespace dvs::video::training
