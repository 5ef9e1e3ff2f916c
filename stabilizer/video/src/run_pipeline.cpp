#include "dvs/video/run_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/path_plot.hpp"
#include "dvs/video/run_queue.hpp"

namespace dvs::video {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Times the predictor's calls, so that the stabilizer's pop() splits into model and mesh time.
class TimedPredictor final : public core::online::VirtualPosePredictor {
 public:
  TimedPredictor(std::unique_ptr<VirtualPosePredictor> inner, double& seconds)
      : inner_(std::move(inner)), seconds_(seconds) {}
  core::Quat predict(const core::PoseSource& real, core::TimeNs t,
                     std::span<const float> flow) override {
    const auto t0 = Clock::now();
    const core::Quat q = inner_->predict(real, t, flow);
    seconds_ += since(t0);
    return q;
  }
  core::TimeNs lookahead_ns() const override { return inner_->lookahead_ns(); }
  core::TimeNs history_ns() const override { return inner_->history_ns(); }
  bool uses_flow() const override { return inner_->uses_flow(); }
  int flow_width() const override { return inner_->flow_width(); }
  int flow_height() const override { return inner_->flow_height(); }
  std::string name() const override { return inner_->name(); }

 private:
  std::unique_ptr<VirtualPosePredictor> inner_;
  double& seconds_;
};

void write_path_csv(const std::filesystem::path& path, const core::smoothing::PosePath& real,
                    const core::smoothing::PosePath& virt) {
  std::ofstream f(path);
  if (!f) {
    throw std::runtime_error(path.string() + ": cannot be written");
  }
  f << "t_ns,real_qx,real_qy,real_qz,real_qw,virtual_qx,virtual_qy,virtual_qz,virtual_qw\n";
  f << std::setprecision(17);
  for (std::size_t i = 0; i < real.size(); ++i) {
    const core::Quat r = core::canonical(real.q[i]);
    const core::Quat v = core::canonical(virt.q[i]);
    f << real.t_ns[i] << ',' << r.x << ',' << r.y << ',' << r.z << ',' << r.w << ',' << v.x << ','
      << v.y << ',' << v.z << ',' << v.w << '\n';
  }
  if (!f) {
    throw std::runtime_error(path.string() + ": write failed");
  }
}

void write_plot(const std::filesystem::path& path, const core::smoothing::PosePath& real,
                const core::smoothing::PosePath& virt) {
  if (real.empty()) {
    return;
  }
  const core::Quat ref = real.q.front();
  const core::TimeNs t0 = real.t_ns.front();
  std::vector<PlotSeries> series{path_series(real, ref, t0, "real", cv::Scalar(60, 60, 220)),
                                 path_series(virt, ref, t0, "virtual", cv::Scalar(200, 120, 0))};
  const cv::Mat img = plot_series(series, "camera rotation, real vs virtual", "degrees");
  if (!cv::imwrite(path.string(), img)) {
    throw std::runtime_error(path.string() + ": cannot write the plot");
  }
}

// Runs `body` on a thread and keeps its exception for the caller.
class Worker {
 public:
  template <typename F>
  explicit Worker(F body) {
    thread_ = std::thread([this, body = std::move(body)]() mutable {
      try {
        body();
      } catch (...) {
        error_ = std::current_exception();
      }
    });
  }
  ~Worker() {
    if (thread_.joinable())
      thread_.join();
  }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  void join() {
    if (thread_.joinable())
      thread_.join();
    if (error_)
      std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace

core::Intrinsics scale_intrinsics(const core::Intrinsics& k, int w, int h) {
  if (k.width == w && k.height == h) {
    return k;
  }
  const double sx = static_cast<double>(w) / k.width;
  const double sy = static_cast<double>(h) / k.height;
  return {k.fx * sx, k.fy * sy, k.cx * sx, k.cy * sy, w, h};
}

RunResult run_stabilizer(const std::filesystem::path& input, const core::SensorLog& log,
                         const std::filesystem::path& output,
                         std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                         const RunOptions& options) {
  const auto start = Clock::now();
  if (!log.intrinsics) {
    throw std::invalid_argument(log.source + ": the sensor log has no intrinsics");
  }
  if (log.gyro.size() < 2) {
    throw std::invalid_argument(log.source + ": the sensor log holds fewer than 2 gyro samples");
  }
  if (options.first_frame < 0 || options.first_frame >= static_cast<long>(log.frames.size())) {
    throw std::invalid_argument(log.source + ": no frame timing for frame " +
                                std::to_string(options.first_frame));
  }
  const long last_frame = options.frame_count < 0
                              ? static_cast<long>(log.frames.size())
                              : std::min<long>(static_cast<long>(log.frames.size()),
                                               options.first_frame + options.frame_count);
  const long expected = last_frame - options.first_frame;

  VideoReader reader(input);
  const cv::Size size(reader.info().width, reader.info().height);
  const double fps = reader.info().fps > 0.0 ? reader.info().fps : 30.0;

  RunResult result;
  result.predictor = predictor->name();
  core::online::OnlineOptions oo;
  oo.intrinsics = scale_intrinsics(*log.intrinsics, size.width, size.height);
  oo.mesh.rows = options.mesh_rows;
  oo.mesh.cols = options.mesh_cols;
  oo.mesh.zoom = options.zoom;
  oo.pipeline = options.pipeline;
  oo.max_deviation_rad = options.limit_to_crop ? -1.0 : 0.0;
  const bool use_flow = predictor->uses_flow();
  const int model_w = predictor->flow_width();
  const int model_h = predictor->flow_height();
  core::online::OnlineStabilizer stab(
      oo, std::make_unique<TimedPredictor>(std::move(predictor), result.stages.model));

  std::optional<FlowFeatures> flow_est;
  std::vector<float> flow_in;
  if (use_flow) {
    flow_est.emplace(FlowFeatureOptions{model_w, model_h, options.flow_width, options.flow_preset},
                     size, video_ois_sampler(log, size));
    flow_in.resize(flow_est->input_size());
  }
  // OIS in the log is in pixels of the log's intrinsics; the mesh wants the video's.
  const double ois_sx = static_cast<double>(size.width) / log.intrinsics->width;
  const double ois_sy = static_cast<double>(size.height) / log.intrinsics->height;

  VideoWriter writer(output, size, fps, options.codec);
  result.fourcc = writer.fourcc();
  std::optional<VideoWriter> sbs;
  const cv::Size sbs_size(size.width / 2 * 2, size.height / 2);
  if (!options.side_by_side.empty()) {
    sbs.emplace(options.side_by_side, sbs_size, fps, options.codec);
  }

  // Decode thread -> compute (this thread) -> encode thread.
  BoundedQueue<cv::Mat> decoded(4);
  struct Encoded {
    cv::Mat out;
    cv::Mat in;  // for the side-by-side video
  };
  BoundedQueue<Encoded> to_encode(4);
  long video_frames = 0;
  bool video_short = false;
  bool video_longer = false;
  auto read_one = [&](cv::Mat& f) {
    const auto t0 = Clock::now();
    const bool ok = reader.read(f);
    result.stages.decode += since(t0);
    return ok;
  };
  auto decode_all = [&] {
    struct CloseOnExit {
      BoundedQueue<cv::Mat>& q;
      ~CloseOnExit() { q.close(); }
    } close_decoded{decoded};
    for (long k = 0; k < last_frame; ++k) {
      cv::Mat f;
      if (!read_one(f)) {
        video_short = true;
        break;
      }
      ++video_frames;
      if (k < options.first_frame)
        continue;
      if (!decoded.push(std::move(f)))
        break;
    }
    if (!video_short && options.frame_count < 0) {
      cv::Mat extra;
      video_longer = reader.read(extra);
    }
    decoded.close();
  };
  cv::Mat half_in, half_out, both;
  auto encode_one = [&](const Encoded& e) {
    const auto t0 = Clock::now();
    writer.write(e.out);
    if (sbs) {
      cv::resize(e.in, half_in, {sbs_size.width / 2, sbs_size.height}, 0, 0, cv::INTER_AREA);
      cv::resize(e.out, half_out, {sbs_size.width / 2, sbs_size.height}, 0, 0, cv::INTER_AREA);
      cv::hconcat(half_in, half_out, both);
      sbs->write(both);
    }
    result.stages.encode += since(t0);
  };
  auto encode_all = [&] {
    try {
      while (auto e = to_encode.pop())
        encode_one(*e);
    } catch (...) {
      to_encode.close();  // the compute thread's pushes stop blocking
      throw;
    }
  };
  // Without threads, frames are read one at a time on this thread (no queue to fill).
  long inline_k = 0;
  auto next_frame = [&]() -> std::optional<cv::Mat> {
    if (options.threaded)
      return decoded.pop();
    while (inline_k < last_frame) {
      cv::Mat f;
      if (!read_one(f)) {
        video_short = true;
        return std::nullopt;
      }
      ++video_frames;
      if (inline_k++ >= options.first_frame)
        return f;
    }
    if (options.frame_count < 0) {
      cv::Mat extra;
      video_longer = reader.read(extra);
    }
    return std::nullopt;
  };

  MeshRenderer renderer(size);
  WarpGrid grid;
  grid.cols = options.mesh_cols;
  grid.rows = options.mesh_rows;
  grid.frame = size;
  grid.span = GridSpan::kFrameEdges;
  grid.x.resize(static_cast<std::size_t>(grid.cols) * grid.rows);
  grid.y.resize(grid.x.size());

  std::deque<cv::Mat> waiting;  // decoded frames whose mesh is not out yet
  std::size_t gyro_next = 0;
  std::size_t ois_next = 0;
  long done = 0;
  auto last_progress = Clock::now();
  auto feed_sensors_until = [&](core::TimeNs t) {
    while (gyro_next < log.gyro.size() && log.gyro[gyro_next].t_ns <= t) {
      stab.push_gyro(log.gyro[gyro_next++]);
    }
    while (ois_next < log.ois.size() && log.ois[ois_next].t_ns <= t) {
      core::OisSample o = log.ois[ois_next++];
      o.ox *= ois_sx;
      o.oy *= ois_sy;
      stab.push_ois(o);
    }
  };
  // pop() runs the predictor (timed by TimedPredictor) and builds the mesh: the rest is mesh time.
  auto timed_pop = [&] {
    const auto t0 = Clock::now();
    const double model_before = result.stages.model;
    auto r = stab.pop();
    result.stages.mesh += since(t0) - (result.stages.model - model_before);
    return r;
  };
  auto drain = [&] {
    while (auto r = timed_pop()) {
      const auto t_mesh = Clock::now();
      for (std::size_t v = 0; v < r->inverse_mesh.size(); ++v) {
        grid.x[v] = static_cast<float>(r->inverse_mesh[v].x);
        grid.y[v] = static_cast<float>(r->inverse_mesh[v].y);
      }
      result.stages.mesh += since(t_mesh);
      result.mesh_unconverged += r->mesh_unconverged;
      result.missing_lookups += r->missing_lookups;
      result.frames_without_full_lookahead += r->look_ahead_complete ? 0 : 1;
      result.real_path.push_back(r->timing.centre_ns(), r->real_pose);
      result.virtual_path.push_back(r->timing.centre_ns(), r->virtual_pose);
      const auto t0 = Clock::now();
      Encoded e;
      renderer.render(grid, waiting.front(), e.out);
      result.stages.render += since(t0);
      if (sbs)
        e.in = std::move(waiting.front());
      waiting.pop_front();
      if (options.threaded) {
        to_encode.push(std::move(e));
      } else {
        encode_one(e);
      }
      ++done;
      if (options.progress && since(last_progress) > 0.5) {
        last_progress = Clock::now();
        options.progress(done, expected, since(start));
      }
    }
  };

  std::optional<Worker> decoder;
  std::optional<Worker> encoder;
  if (options.threaded) {
    decoder.emplace(decode_all);
    encoder.emplace(encode_all);
  }
  try {
    long k = options.first_frame;
    while (auto f = next_frame()) {
      const core::FrameTiming& timing = log.frames[static_cast<std::size_t>(k)];
      std::span<const float> flow;
      if (flow_est) {
        const auto t0 = Clock::now();
        if (flow_est->push(*f, timing, flow_in)) {
          flow = flow_in;
        }
        result.stages.flow += since(t0);
      }
      // The gyro that has arrived by the end of this frame's readout.
      feed_sensors_until(timing.t_start_ns + timing.readout_ns);
      stab.push_frame(timing, flow);
      waiting.push_back(std::move(*f));
      drain();
      ++k;
    }
    if (decoder)
      decoder->join();  // rethrows a decode error
    feed_sensors_until(log.gyro.back().t_ns + 1);
    stab.finish();
    drain();
  } catch (...) {
    decoded.close();
    to_encode.close();
    throw;  // the writers' destructors remove their temporary files
  }
  to_encode.close();
  if (decoder)
    decoder->join();
  if (encoder)
    encoder->join();
  if (video_short && video_frames < last_frame) {
    throw VideoError(input.string() + ": the video has " + std::to_string(video_frames) +
                     " frames, the sensor log times " + std::to_string(log.frames.size()) +
                     " (mismatched frame count)");
  }
  if (video_longer) {
    throw VideoError(input.string() + ": the video has more frames than the " +
                     std::to_string(log.frames.size()) +
                     " the sensor log times (mismatched frame count)");
  }
  writer.close();
  if (sbs)
    sbs->close();
  result.frames = done;
  if (!options.path_csv.empty()) {
    write_path_csv(options.path_csv, result.real_path, result.virtual_path);
  }
  if (!options.plot_png.empty()) {
    write_plot(options.plot_png, result.real_path, result.virtual_path);
  }
  result.seconds = since(start);
  return result;
}

}  // namespace dvs::video
