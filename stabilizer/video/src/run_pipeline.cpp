#include "dvs/video/run_pipeline.hpp"

#include "dvs/core/smoothing/camera_path_csv.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/i420_render.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/path_plot.hpp"
#include "dvs/video/run_queue.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "image_codec.hpp"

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
  void set_frame_camera(const core::Intrinsics& camera, core::TimeNs readout_ns) override {
    inner_->set_frame_camera(camera, readout_ns);
  }
  std::string name() const override { return inner_->name(); }

 private:
  std::unique_ptr<VirtualPosePredictor> inner_;
  double& seconds_;
};

std::string plot_bytes(const std::filesystem::path& path, const core::smoothing::PosePath& real,
                       const core::smoothing::PosePath& virt) {
  if (real.empty()) {
    throw VideoError(path.string() + ": no frames to plot");
  }
  const core::Quat ref = real.q.front();
  const core::TimeNs t0 = real.t_ns.front();
  std::vector<PlotSeries> series{path_series(real, ref, t0, "real", cv::Scalar(60, 60, 220)),
                                 path_series(virt, ref, t0, "virtual", cv::Scalar(200, 120, 0))};
  const cv::Mat img = plot_series(series, "camera rotation, real vs virtual", "degrees");
  return write_png_bytes(img);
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

RunResult run_stabilizer(const VideoSource& input, const core::SensorLog& log,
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

  // Every output: not an input, not another output, creatable, allowed to replace what is there.
  // All of it before a frame is decoded.
  const core::Overwrite policy = options.encode.overwrite;
  {
    std::vector<core::NamedPath> ins;
    for (const auto& f : input.files()) {
      ins.push_back({input.is_images() ? "input image" : "input video", f});
    }
    const std::vector<core::NamedPath> outs{{"output", output},
                                            {"--side-by-side output", options.side_by_side},
                                            {"--path-csv output", options.path_csv},
                                            {"--plot output", options.plot_png}};
    core::check_distinct_files(ins, outs);
    for (const core::NamedPath& o : outs) {
      if (!o.path.empty()) {
        core::check_output_target(o.path, policy);
      }
    }
    if (!options.plot_png.empty() && !is_png_path(options.plot_png)) {
      throw VideoError(options.plot_png.string() + ": unknown image format for the extension '" +
                       options.plot_png.extension().string() + "' (use .png)");
    }
  }

  const std::string forced = options.encode.pix_fmt;
  ReadOptions read_options;
  read_options.layout = PixelLayout::kI420;
  read_options.keep_depth =
      options.keep_depth && forced != "yuv420p" && options.encode.codec != Codec::kMp4v;
  read_options.decoder_threads = options.threaded ? 1 : 0;  // the pipeline's own decode thread
  VideoReader reader(input, read_options);
  const cv::Size size(reader.info().width, reader.info().height);
  const double fps = reader.info().fps > 0.0 ? reader.info().fps : 30.0;
  const bool deep_in = reader.sample_bits() > 8;

  RunResult result;
  result.predictor = predictor->name();
  core::online::OnlineOptions oo;
  oo.intrinsics = scale_intrinsics(*log.intrinsics, size.width, size.height);
  if (options.lens) {
    oo.lens = options.lens->scaled_to(size.width, size.height);
    oo.intrinsics = oo.lens->intrinsics();
    oo.lens_output = options.lens_output;
  }
  oo.horizon = options.horizon;
  oo.mesh.rows = options.mesh_rows;
  oo.mesh.cols = options.mesh_cols;
  oo.mesh.zoom = options.zoom;
  oo.pipeline = options.pipeline;
  oo.max_deviation_rad = options.limit_to_crop ? -1.0 : 0.0;
  // Horizon lock reads its gravity estimate as of the frame's release, which takes in whatever
  // accelerometer samples have arrived by then: fed early, more of them would have.
  const bool feed_early = options.feed_sensors_early && !options.horizon;
  if (feed_early && log.gyro.size() >= 2) {
    // Fed early, the rings also hold the look-ahead past the newest frame: room for the default
    // capacity's span (8 s at 1 kHz) plus that, whatever the log's rate.
    const double span_s = static_cast<double>(log.gyro.back().t_ns - log.gyro.front().t_ns) * 1e-9;
    const double rate_hz = span_s > 0.0 ? static_cast<double>(log.gyro.size() - 1) / span_s : 0.0;
    const auto extra = static_cast<std::size_t>(
        std::ceil(rate_hz * static_cast<double>(predictor->lookahead_ns()) * 1e-9));
    oo.gyro_capacity += extra;
    oo.ois_capacity += extra;
  }
  if (!feed_early) {
    // Fed live, the frames of one look-ahead wait for it: room for them at any frame rate (a
    // 1 s look-ahead at 120 fps holds 120 frames, beyond the default bound).
    const core::TimeNs wait_ns = predictor->lookahead_ns() + 1'000'000'000;  // + any readout
    std::size_t most = 0;
    for (std::size_t a = 0, b = 0; a < log.frames.size(); ++a) {
      while (b < log.frames.size() &&
             log.frames[b].t_start_ns <= log.frames[a].t_start_ns + wait_ns)
        ++b;
      most = std::max(most, b - a);
    }
    oo.max_pending_frames = std::max(oo.max_pending_frames, most + 1);
  }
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

  // The encoders take the decoder's 4:2:0 planes; timestamps are the input's.
  EncodeOptions eo = options.encode;
  eo.layout = PixelLayout::kI420;
  if (eo.pix_fmt.empty()) {
    eo.pix_fmt = deep_in && eo.codec != Codec::kMp4v ? "yuv420p10le" : "yuv420p";
  }
  const bool deep_out = eo.pix_fmt == "yuv420p10le";
  if (options.copy_streams && !input.is_images()) {
    eo.copy_from = input.video;
  }
  if (options.first_frame > 0 || last_frame < static_cast<long>(log.frames.size())) {
    // A part of the input: the output (and its copied audio) starts at the first frame written.
    std::vector<std::int64_t> times;
    if (input.is_images()) {
      for (long k = 0; k <= last_frame; ++k) {
        times.push_back(std::llround(static_cast<double>(k) * 1e9 / input.images_fps));
      }
    } else {
      times = read_frame_times_ns(input.video);
    }
    if (options.first_frame < static_cast<long>(times.size())) {
      eo.time_origin_ns = times[static_cast<std::size_t>(options.first_frame)];
    }
    if (last_frame < static_cast<long>(times.size())) {
      eo.time_end_ns = times[static_cast<std::size_t>(last_frame)] - eo.time_origin_ns;
    }
  }
  VideoWriter writer(output, size, fps, eo);
  result.fourcc = writer.fourcc();
  result.pix_fmt = writer.pix_fmt();
  result.copied_streams = writer.copied_streams();
  result.notes = writer.notes();
  std::optional<VideoWriter> sbs;
  const int half_w = size.width / 2 / 2 * 2;
  const int half_h = size.height / 2 / 2 * 2;
  const cv::Size sbs_size(2 * half_w, half_h);
  if (!options.side_by_side.empty()) {
    if (half_w < 2 || half_h < 2) {
      throw VideoError(options.side_by_side.string() +
                       ": the video is too small for a side by side");
    }
    sbs.emplace(options.side_by_side, sbs_size, fps, eo);
  }
  std::optional<core::OutputFile> csv_file;
  std::optional<core::OutputFile> plot_file;
  if (!options.path_csv.empty()) {
    csv_file.emplace(options.path_csv, policy);
  }
  if (!options.plot_png.empty()) {
    plot_file.emplace(options.plot_png, policy);
  }

  // Black outside the crop: Y at the range's black, chroma at its middle.
  const bool full_range = reader.info().full_range;
  const double scale = deep_in ? 4.0 : 1.0;
  RenderOptions y_options;
  y_options.border_value = cv::Scalar::all((full_range ? 0.0 : 16.0) * scale);
  RenderOptions c_options;
  c_options.border_value = cv::Scalar::all(128.0 * scale);

  // Decoded frames stay in the decoder's buffers (I420Planes owns a reference) until rendered.
  struct Decoded {
    I420Planes frame;
    std::int64_t pts_ns = 0;
  };
  struct ToRender {
    I420Planes in;
    std::vector<float> x, y;
    std::int64_t pts_ns = 0;
  };
  struct ToEncode {
    cv::Mat out;
    I420Planes in;  // for the side-by-side video
    std::int64_t pts_ns = 0;
  };
  // Decode thread -> compute (this thread: flow, model, mesh) -> render thread -> encode thread.
  BoundedQueue<Decoded> decoded(4);
  BoundedQueue<ToRender> to_render(3);
  BoundedQueue<ToEncode> to_encode(3);
  // Rendered frames go back to the renderer once encoded; decoded frames go back to the decoder's
  // own pool when their last I420Planes lets go (once rendered, or encoded for the side by side).
  FramePool free_outputs(6);
  long video_frames = 0;
  bool video_short = false;
  bool video_longer = false;
  auto read_one = [&](Decoded& d) {
    const auto t0 = Clock::now();
    const bool ok = reader.read_planes(d.frame);
    d.pts_ns = reader.pts_ns();
    result.stages.decode += since(t0);
    return ok;
  };
  auto decode_all = [&] {
    struct CloseOnExit {
      BoundedQueue<Decoded>& q;
      ~CloseOnExit() { q.close(); }
    } close_decoded{decoded};
    for (long k = 0; k < last_frame; ++k) {
      Decoded d;
      if (!read_one(d)) {
        video_short = true;
        break;
      }
      ++video_frames;
      if (k < options.first_frame)
        continue;
      if (!decoded.push(std::move(d)))
        break;
    }
    if (!video_short && options.frame_count < 0) {
      cv::Mat extra;
      video_longer = reader.read(extra);
    }
  };

  // Render: the mesh on Y, the same mesh with its vertices halved on U and V.
  I420Renderer warp(size, y_options, c_options);
  WarpGrid grid;
  grid.cols = options.mesh_cols;
  grid.rows = options.mesh_rows;
  grid.frame = size;
  grid.span = GridSpan::kFrameEdges;
  auto render_one = [&](ToRender& r) {
    const auto t0 = Clock::now();
    grid.x = std::move(r.x);
    grid.y = std::move(r.y);
    ToEncode e;
    e.pts_ns = r.pts_ns;
    e.out = free_outputs.take();
    warp.render(grid, r.in, e.out);
    if (deep_out && !deep_in) {
      e.out.convertTo(e.out, CV_16U, 4.0);
    }
    if (sbs) {
      e.in = std::move(r.in);
    }
    result.stages.render += since(t0);
    return e;
  };
  cv::Mat both;
  auto encode_one = [&](ToEncode& e) {
    const auto t0 = Clock::now();
    writer.write(e.out, e.pts_ns);
    if (sbs) {
      I420Planes pi = e.in;
      if (deep_out && !deep_in) {
        for (cv::Mat* plane : {&pi.y, &pi.u, &pi.v}) {
          cv::Mat deep;
          plane->convertTo(deep, CV_16U, 4.0);
          *plane = deep;
        }
      }
      both.create(sbs_size.height * 3 / 2, sbs_size.width, e.out.type());
      I420Planes b = i420_planes_of(both, sbs_size);
      const I420Planes po = i420_planes_of(e.out, size);
      const int hw = half_w;
      const int hh = half_h;
      cv::Mat bl = b.y(cv::Rect(0, 0, hw, hh)), br = b.y(cv::Rect(hw, 0, hw, hh));
      cv::resize(pi.y, bl, bl.size(), 0, 0, cv::INTER_AREA);
      cv::resize(po.y, br, br.size(), 0, 0, cv::INTER_AREA);
      for (int c = 0; c < 2; ++c) {
        cv::Mat& dst = c == 0 ? b.u : b.v;
        cv::Mat l = dst(cv::Rect(0, 0, hw / 2, hh / 2)),
                r = dst(cv::Rect(hw / 2, 0, hw / 2, hh / 2));
        cv::resize(c == 0 ? pi.u : pi.v, l, l.size(), 0, 0, cv::INTER_AREA);
        cv::resize(c == 0 ? po.u : po.v, r, r.size(), 0, 0, cv::INTER_AREA);
      }
      sbs->write(both, e.pts_ns);
    }
    free_outputs.give(std::move(e.out));
    result.stages.encode += since(t0);
  };
  auto render_all = [&] {
    struct CloseOnExit {
      BoundedQueue<ToEncode>& q;
      ~CloseOnExit() { q.close(); }
    } close_encode{to_encode};
    try {
      while (auto r = to_render.pop()) {
        if (!to_encode.push(render_one(*r)))
          break;
      }
    } catch (...) {
      to_render.close();  // the compute thread's pushes stop blocking
      throw;
    }
  };
  auto encode_all = [&] {
    try {
      while (auto e = to_encode.pop())
        encode_one(*e);
    } catch (...) {
      to_encode.close();
      to_render.close();
      throw;
    }
  };
  // Without threads, frames are read one at a time on this thread (no queue to fill).
  long inline_k = 0;
  auto next_frame = [&]() -> std::optional<Decoded> {
    if (options.threaded)
      return decoded.pop();
    while (inline_k < last_frame) {
      Decoded d;
      if (!read_one(d)) {
        video_short = true;
        return std::nullopt;
      }
      ++video_frames;
      if (inline_k++ >= options.first_frame)
        return d;
    }
    if (options.frame_count < 0) {
      cv::Mat extra;
      video_longer = reader.read(extra);
    }
    return std::nullopt;
  };

  std::deque<Decoded> waiting;  // decoded frames whose mesh is not out yet
  std::size_t gyro_next = 0;
  std::size_t ois_next = 0;
  std::size_t accel_next = 0;
  bool sensors_ended = false;
  long done = 0;
  auto last_progress = Clock::now();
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
      ToRender job;
      job.x.resize(r->inverse_mesh.size());
      job.y.resize(r->inverse_mesh.size());
      for (std::size_t v = 0; v < r->inverse_mesh.size(); ++v) {
        job.x[v] = static_cast<float>(r->inverse_mesh[v].x);
        job.y[v] = static_cast<float>(r->inverse_mesh[v].y);
      }
      result.stages.mesh += since(t_mesh);
      result.mesh_unconverged += r->mesh_unconverged;
      if (r->horizon_strength) {
        ++result.horizon_frames;
        result.horizon_min_strength = std::min(result.horizon_min_strength, *r->horizon_strength);
      }
      result.missing_lookups += r->missing_lookups;
      result.frames_without_full_lookahead += r->look_ahead_complete ? 0 : 1;
      result.real_path.push_back(r->timing.centre_ns(), r->real_pose);
      result.virtual_path.push_back(r->timing.centre_ns(), r->virtual_pose);
      job.in = std::move(waiting.front().frame);
      job.pts_ns = waiting.front().pts_ns;
      waiting.pop_front();
      if (options.threaded) {
        if (!to_render.push(std::move(job)))
          throw VideoError("the render or encode thread stopped");  // its error is rethrown
      } else {
        ToEncode e = render_one(job);
        encode_one(e);
      }
      ++done;
      if (options.progress && since(last_progress) > 0.5) {
        last_progress = Clock::now();
        options.progress(done, expected, since(start));
      }
    }
  };

  // A fast gyro can fill the bounded queue within one frame's worth of samples while a frame is
  // ready: the stabilizer then refuses the push (FramesNotTakenError) instead of dropping data
  // that frame needs, and the frames are taken out before the push is repeated.
  auto feed_sensors_until = [&](core::TimeNs t) {
    while (gyro_next < log.gyro.size() && log.gyro[gyro_next].t_ns <= t) {
      try {
        stab.push_gyro(log.gyro[gyro_next]);
      } catch (const core::online::FramesNotTakenError&) {
        drain();
        stab.push_gyro(log.gyro[gyro_next]);
      }
      ++gyro_next;
    }
    while (ois_next < log.ois.size() && log.ois[ois_next].t_ns <= t) {
      core::OisSample o = log.ois[ois_next];
      o.ox *= ois_sx;
      o.oy *= ois_sy;
      try {
        stab.push_ois(o);
      } catch (const core::online::FramesNotTakenError&) {
        drain();
        stab.push_ois(o);
      }
      ++ois_next;
    }
    while (accel_next < options.accel.size() && options.accel[accel_next].t_ns <= t) {
      stab.push_accel(options.accel[accel_next++]);
    }
    // A log that ends with the video (as a camera's does) runs out before the last frames: they
    // then leave as they come, their look-ahead shrunk to the log (OnlineStabilizer::end_sensors),
    // rather than pile up beyond max_pending_frames at a high frame rate until finish().
    if (gyro_next == log.gyro.size() && ois_next == log.ois.size() &&
        accel_next == options.accel.size() && !sensors_ended) {
      stab.end_sensors();
      sensors_ended = true;
    }
  };

  const core::TimeNs feed_early_ns = feed_early ? stab.predictor().lookahead_ns() : 0;
  const LumaFormat luma = luma_format_of(reader);
  std::optional<Worker> decoder;
  std::optional<Worker> renderer;
  std::optional<Worker> encoder;
  if (options.threaded) {
    decoder.emplace(decode_all);
    renderer.emplace(render_all);
    encoder.emplace(encode_all);
  }
  try {
    long k = options.first_frame;
    while (auto f = next_frame()) {
      const core::FrameTiming& timing = log.frames[static_cast<std::size_t>(k)];
      std::span<const float> flow;
      if (flow_est) {
        const auto t0 = Clock::now();
        if (flow_est->push_luma(f->frame.y, luma, timing, flow_in)) {
          flow = flow_in;
        }
        result.stages.flow += since(t0);
      }
      // The gyro that has arrived by the end of this frame's readout, or (the default) that and
      // the frame's look-ahead, so that the frame need not wait for it (RunOptions says why).
      feed_sensors_until(timing.t_start_ns + timing.readout_ns + feed_early_ns);
      stab.push_frame(timing, flow);
      waiting.push_back(std::move(*f));
      result.max_frames_waiting =
          std::max(result.max_frames_waiting, static_cast<long>(waiting.size()));
      drain();
      ++k;
    }
    if (decoder)
      decoder->join();  // rethrows a decode error
    // The rest of the look-ahead, in steps so that frames leave before the bounded gyro ring
    // would drop their samples (a long log past the last frame would otherwise push them out).
    if (k > options.first_frame) {
      const core::TimeNs end = log.frames[static_cast<std::size_t>(k - 1)].t_start_ns;
      for (core::TimeNs t = end; gyro_next < log.gyro.size() && t <= end + 2'000'000'000;
           t += 20'000'000) {
        feed_sensors_until(t);
        drain();
      }
    }
    stab.finish();
    drain();
  } catch (...) {
    decoded.close();
    to_render.close();
    to_encode.close();
    // A worker's own error is the cause: rethrow it rather than the symptom seen here.
    if (encoder)
      encoder->join();
    if (renderer)
      renderer->join();
    if (decoder)
      decoder->join();
    throw;  // the writers' destructors remove their temporary files
  }
  to_render.close();
  if (decoder)
    decoder->join();
  if (renderer)
    renderer->join();
  if (encoder)
    encoder->join();
  if (video_short && video_frames < last_frame) {
    throw VideoError(input.describe() + ": the video has " + std::to_string(video_frames) +
                     " frames, the sensor log times " + std::to_string(log.frames.size()) +
                     " (mismatched frame count)");
  }
  if (video_longer) {
    throw VideoError(input.describe() + ": the video has more frames than the " +
                     std::to_string(log.frames.size()) +
                     " the sensor log times (mismatched frame count)");
  }
  result.frames = done;
  // Side files are complete in memory before the first rename; then every output is renamed.
  std::string csv_text;
  std::string plot_png;
  if (csv_file) {
    csv_text = core::smoothing::format_camera_path_csv(result.real_path, result.virtual_path,
                                                       options.first_frame);
    csv_file->write_all(csv_text.data(), csv_text.size());
  }
  if (plot_file) {
    plot_png = plot_bytes(options.plot_png, result.real_path, result.virtual_path);
    plot_file->write_all(plot_png.data(), plot_png.size());
  }
  writer.close();
  if (sbs)
    sbs->close();
  if (csv_file)
    csv_file->commit();
  if (plot_file)
    plot_file->commit();
  result.seconds = since(start);
  return result;
}

}  // namespace dvs::video
