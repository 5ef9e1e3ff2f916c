#include "dvs/video/gyro_stabilize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/smoothing/crop_limit.hpp"
#include "dvs/video/mesh_render.hpp"

namespace dvs::video {

GyroBaseline parse_gyro_baseline(const std::string& name) {
  if (name == "none")
    return GyroBaseline::kNone;
  if (name == "exponential" || name == "eis")
    return GyroBaseline::kExponential;
  if (name == "gaussian")
    return GyroBaseline::kGaussian;
  throw std::invalid_argument("unknown baseline '" + name +
                              "' (expected none, exponential or gaussian)");
}

const char* to_string(GyroBaseline method) {
  switch (method) {
    case GyroBaseline::kNone:
      return "none";
    case GyroBaseline::kExponential:
      return "exponential";
    case GyroBaseline::kGaussian:
      return "gaussian";
  }
  return "?";
}

namespace {
void check_log(const core::SensorLog& log) {
  if (log.gyro.size() < 2) {
    throw std::invalid_argument(log.source + ": the sensor log holds fewer than 2 gyro samples");
  }
  if (log.frames.empty()) {
    throw std::invalid_argument(log.source + ": the sensor log has no frame timing");
  }
  if (!log.intrinsics) {
    throw std::invalid_argument(log.source + ": the sensor log has no intrinsics");
  }
}
}  // namespace

core::smoothing::PosePath baseline_virtual_path(const core::SensorLog& log,
                                                const GyroStabilizeOptions& options) {
  check_log(log);
  const auto track = core::OrientationTrack::from_gyro(log.gyro);
  const core::smoothing::OrientationFn real = [&](core::TimeNs t) { return track.at(t).q; };
  std::vector<core::TimeNs> times;
  for (const auto& f : log.frames) {
    times.push_back(f.centre_ns());
  }
  // The limit is applied to each method's output; it never feeds back into a smoother's state
  // (as in dvs_run's online stabilizer).
  const core::smoothing::CropLimit crop =
      options.limit_to_crop
          ? core::smoothing::CropLimit::pinhole_window(*log.intrinsics, options.zoom)
          : core::smoothing::CropLimit();
  const auto limited = [&](const core::smoothing::PosePath& unlimited) {
    core::smoothing::PosePath p;
    for (std::size_t i = 0; i < times.size(); ++i) {
      p.push_back(times[i], crop.limit(unlimited.q[i], real(times[i])));
    }
    return p;
  };
  if (options.given_path) {
    if (options.given_path->empty()) {
      throw std::invalid_argument("the given virtual path is empty");
    }
    core::smoothing::PosePath p;
    for (const auto t : times) {
      p.push_back(t, crop.limit(options.given_path->at(t), real(t)));
    }
    return p;
  }
  switch (options.method) {
    case GyroBaseline::kNone: {
      core::smoothing::PosePath p;
      for (const auto t : times)
        p.push_back(t, real(t));
      return p;
    }
    case GyroBaseline::kExponential: {
      auto o = options.exponential;
      o.max_deviation_rad = 0.0;
      return limited(core::smoothing::causal_exponential_path(real, times, o));
    }
    case GyroBaseline::kGaussian: {
      auto o = options.gaussian;
      o.max_deviation_rad = 0.0;
      return limited(core::smoothing::offline_gaussian_path(real, times, o));
    }
  }
  throw std::logic_error("unhandled baseline");
}

GyroStabilizeResult stabilize_with_baseline(const std::filesystem::path& input,
                                            const core::SensorLog& log,
                                            const std::filesystem::path& output,
                                            const GyroStabilizeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_log(log);
  VideoReader reader(input);
  const cv::Size size(reader.info().width, reader.info().height);
  // The log for the video's frames: its intrinsics and OIS offsets together.
  core::SensorLog scaled = log.scaled_to(size.width, size.height);
  std::optional<core::LensModel> lens;
  if (options.lens) {
    lens = options.lens->scaled_to(size.width, size.height);
    scaled.intrinsics = lens->intrinsics();
  }
  const core::Intrinsics& k = *scaled.intrinsics;
  GyroStabilizeResult result;
  result.virtual_path = baseline_virtual_path(scaled, options);
  const auto track = core::OrientationTrack::from_gyro(log.gyro);

  core::WarpMeshParams mp;
  mp.rows = options.mesh_rows;
  mp.cols = options.mesh_cols;
  mp.zoom = options.zoom;
  core::RollingShutterWarp warp = lens ? core::RollingShutterWarp(*lens, mp, options.lens_output)
                                       : core::RollingShutterWarp(k, mp);
  std::vector<core::RowPose> rows(static_cast<std::size_t>(mp.rows));
  std::vector<core::MeshPoint> vertices(warp.vertex_count());
  WarpGrid grid;
  grid.cols = mp.cols;
  grid.rows = mp.rows;
  grid.frame = size;
  grid.span = GridSpan::kFrameEdges;
  grid.x.resize(vertices.size());
  grid.y.resize(vertices.size());
  MeshRenderer renderer(size);
  const double fps = reader.info().fps > 0.0 ? reader.info().fps : 30.0;
  EncodeOptions encode;
  encode.codec = options.codec;
  encode.overwrite = options.overwrite;
  VideoWriter writer(output, size, fps, encode);
  cv::Mat frame, out;
  long k_frame = 0;
  while ((options.max_frames <= 0 || k_frame < options.max_frames) && reader.read(frame)) {
    if (k_frame >= static_cast<long>(log.frames.size())) {
      throw VideoError(input.string() + ": the video has more frames than the sensor log (" +
                       std::to_string(log.frames.size()) + ")");
    }
    const auto& timing = log.frames[static_cast<std::size_t>(k_frame)];
    core::sample_row_poses(track, scaled.ois, timing, rows);
    warp.set_frame(rows, result.virtual_path.q[static_cast<std::size_t>(k_frame)]);
    result.mesh_not_converged += warp.inverse_mesh(vertices);
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      grid.x[v] = static_cast<float>(vertices[v].x);
      grid.y[v] = static_cast<float>(vertices[v].y);
    }
    renderer.render(grid, frame, out);
    writer.write(out);
    result.real_path.push_back(timing.centre_ns(), track.at(timing.centre_ns()).q);
    ++k_frame;
  }
  writer.close();
  result.frames = k_frame;
  result.virtual_path.t_ns.resize(static_cast<std::size_t>(k_frame));
  result.virtual_path.q.resize(static_cast<std::size_t>(k_frame));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace dvs::video
