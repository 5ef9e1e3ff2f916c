#include "dvs/video/pipeline/decoder_stage.hpp"

#include <string>

namespace dvs::video::pipeline {

bool DecoderStage::read_one(DecodedFrame& d) {
  const auto t0 = Clock::now();
  const bool ok = reader_.read_planes(d.frame);
  d.pts_ns = reader_.pts_ns();
  seconds_ += since(t0);
  return ok;
}

std::optional<DecodedFrame> DecoderStage::next() {
  while (k_ < last_frame_) {
    DecodedFrame d;
    if (!read_one(d)) {
      video_short_ = true;
      return std::nullopt;
    }
    ++video_frames_;
    if (k_++ >= first_frame_)
      return d;
  }
  if (to_the_end_) {
    cv::Mat extra;
    video_longer_ = reader_.read(extra);
  }
  return std::nullopt;
}

void DecoderStage::run(BoundedQueue<DecodedFrame>& out) {
  struct CloseOnExit {
    BoundedQueue<DecodedFrame>& q;
    ~CloseOnExit() { q.close(); }
  } close_out{out};
  while (auto d = next()) {
    if (!out.push(std::move(*d)))
      break;
  }
}

void DecoderStage::check_frame_count(const VideoSource& input, std::size_t log_frames) const {
  if (video_short_ && video_frames_ < last_frame_) {
    throw VideoError(input.describe() + ": the video has " + std::to_string(video_frames_) +
                     " frames, the sensor log times " + std::to_string(log_frames) +
                     " (mismatched frame count)");
  }
  if (video_longer_) {
    throw VideoError(input.describe() + ": the video has more frames than the " +
                     std::to_string(log_frames) + " the sensor log times (mismatched frame count)");
  }
}

}  // namespace dvs::video::pipeline
