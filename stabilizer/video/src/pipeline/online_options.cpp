#include <algorithm>
#include <cmath>

#include "dvs/video/pipeline/stabilize_stage.hpp"

namespace dvs::video::pipeline {

bool feeds_sensors_early(const RunOptions& options) {
  // Horizon lock reads its gravity estimate as of the frame's release, which takes in whatever
  // accelerometer samples have arrived by then: fed early, more of them would have.
  return options.feed_sensors_early && !options.horizon;
}

core::online::OnlineOptions online_options(const core::SensorLog& log, const RunOptions& options,
                                           cv::Size frame,
                                           const core::online::VirtualPosePredictor& predictor) {
  core::online::OnlineOptions oo;
  oo.intrinsics = scale_intrinsics(*log.intrinsics, frame.width, frame.height);
  if (options.lens) {
    oo.lens = options.lens->scaled_to(frame.width, frame.height);
    oo.intrinsics = oo.lens->intrinsics();
    oo.lens_output = options.lens_output;
  }
  oo.horizon = options.horizon;
  oo.mesh.rows = options.mesh_rows;
  oo.mesh.cols = options.mesh_cols;
  oo.mesh.zoom = options.zoom;
  oo.pipeline = options.pipeline;
  oo.max_deviation_rad = options.limit_to_crop ? -1.0 : 0.0;
  const bool feed_early = feeds_sensors_early(options);
  if (feed_early && log.gyro.size() >= 2) {
    // Fed early, the rings also hold the look-ahead past the newest frame: room for the default
    // capacity's span (8 s at 1 kHz) plus that, whatever the log's rate.
    const double span_s = static_cast<double>(log.gyro.back().t_ns - log.gyro.front().t_ns) * 1e-9;
    const double rate_hz = span_s > 0.0 ? static_cast<double>(log.gyro.size() - 1) / span_s : 0.0;
    const auto extra = static_cast<std::size_t>(
        std::ceil(rate_hz * static_cast<double>(predictor.lookahead_ns()) * 1e-9));
    oo.gyro_capacity += extra;
    oo.ois_capacity += extra;
  }
  if (!feed_early) {
    // Fed live, the frames of one look-ahead wait for it: room for them at any frame rate (a
    // 1 s look-ahead at 120 fps holds 120 frames, beyond the default bound).
    const core::TimeNs wait_ns = predictor.lookahead_ns() + 1'000'000'000;  // + any readout
    std::size_t most = 0;
    for (std::size_t a = 0, b = 0; a < log.frames.size(); ++a) {
      while (b < log.frames.size() &&
             log.frames[b].t_start_ns <= log.frames[a].t_start_ns + wait_ns)
        ++b;
      most = std::max(most, b - a);
    }
    oo.max_pending_frames = std::max(oo.max_pending_frames, most + 1);
  }
  return oo;
}

}  // namespace dvs::video::pipeline
