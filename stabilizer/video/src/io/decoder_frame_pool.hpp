// Decoded-frame buffers backed by transparent huge pages. dvs_run keeps about twice as many
// decoded frames alive as a plain transcode (the look-ahead and the stage queues), so FFmpeg's
// own pool allocates and faults in about 30 more 1080p frames, one 4 KiB page at a time: on
// this project's VMs a 3 MB frame costs about 4 ms of page faults that way. Frames from this
// pool come from anonymous mappings advised as huge pages (a few faults per frame), zeroed by
// the kernel as FFmpeg's own pool zeroes its buffers, and are reused like FFmpeg's.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
}

#include <cstddef>
#include <memory>

namespace dvs::video::av {

// Declare it before the decoder context it serves, so that it outlives the decoder's threads.
// Frames still held when it goes keep their buffers until they are unreferenced.
class DecoderFramePool {
 public:
  DecoderFramePool();
  ~DecoderFramePool();
  DecoderFramePool(const DecoderFramePool&) = delete;
  DecoderFramePool& operator=(const DecoderFramePool&) = delete;

  // Becomes `dec`'s get_buffer2 (call before avcodec_open2). Decoders or formats it does not
  // serve (no direct rendering; hardware, palette or bitstream formats) get FFmpeg's default.
  void install(AVCodecContext* dec);
  // How many frame buffers it has mapped so far (tests: the pool is in use).
  std::size_t buffers_mapped() const;

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace dvs::video::av
