#pragma once

#include <cstddef>
#include <optional>

#include "dvs/video/pipeline/frames.hpp"
#include "dvs/video/run_queue.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::video::pipeline {

// Decodes frames [0, last_frame) of the video and hands on those from first_frame on; with
// to_the_end, reads one more to find a video longer than the log.
class DecoderStage {
 public:
  // `seconds`: where the decoding time accumulates.
  DecoderStage(VideoReader& reader, long first_frame, long last_frame, bool to_the_end,
               double& seconds)
      : reader_(reader),
        first_frame_(first_frame),
        last_frame_(last_frame),
        to_the_end_(to_the_end),
        seconds_(seconds) {}

  // The next frame to stabilize, or nullopt at the end of the range or of the video.
  std::optional<DecodedFrame> next();
  // The decode thread: every frame into `out`, which is closed at the end or on an error.
  void run(BoundedQueue<DecodedFrame>& out);
  // Throws VideoError when the video has fewer frames than the range or more than the log.
  void check_frame_count(const VideoSource& input, std::size_t log_frames) const;

 private:
  bool read_one(DecodedFrame& d);

  VideoReader& reader_;
  long first_frame_;
  long last_frame_;
  bool to_the_end_;
  double& seconds_;
  long k_ = 0;  // the next frame of the video
  long video_frames_ = 0;
  bool video_short_ = false;
  bool video_longer_ = false;
};

}  // namespace dvs::video::pipeline
