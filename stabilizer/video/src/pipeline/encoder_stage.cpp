#include "dvs/video/pipeline/encoder_stage.hpp"

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "dvs/video/video_timestamps.hpp"

namespace dvs::video::pipeline {

EncodeOptions encode_options(const VideoSource& input, const core::SensorLog& log,
                             const RunOptions& options, bool deep_in, long last_frame) {
  // The encoders take the decoder's 4:2:0 planes; timestamps are the input's.
  EncodeOptions eo = options.encode;
  eo.layout = PixelLayout::kI420;
  if (eo.pix_fmt.empty()) {
    eo.pix_fmt = deep_in && eo.codec != Codec::kMp4v ? "yuv420p10le" : "yuv420p";
  }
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
  return eo;
}

void EncoderStage::encode(RenderedFrame& e) {
  const auto t0 = Clock::now();
  writer_.write(e.out, e.pts_ns);
  if (side_by_side_.enabled()) {
    side_by_side_.write(e.in, e.out, e.pts_ns);
  }
  pool_.give(std::move(e.out));
  seconds_ += since(t0);
}

void EncoderStage::run(BoundedQueue<RenderedFrame>& in, BoundedQueue<MeshedFrame>& upstream) {
  try {
    while (auto e = in.pop())
      encode(*e);
  } catch (...) {
    in.close();
    upstream.close();
    throw;
  }
}

}  // namespace dvs::video::pipeline
