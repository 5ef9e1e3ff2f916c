// Private: the encoder for an output (container, codec, pixel format, preset, CRF), checked
// before anything is created, and its quality settings.
#pragma once

#include <filesystem>

#include "dvs/video/video_io.hpp"
#include "io/av_util.hpp"

namespace dvs::video {

// Everything about an output that can be checked without creating it: the folder and the
// overwrite policy, the container from the extension, the encoder, the pixel format, the preset
// and the CRF. Throws VideoError or core::OutputError (core::OutputRefused for an existing file)
// naming the cause.
struct EncoderChoice {
  const AVOutputFormat* ofmt = nullptr;
  const AVCodec* codec = nullptr;
  AVPixelFormat pix_fmt = AV_PIX_FMT_YUV420P;
};

EncoderChoice choose_encoder(const std::filesystem::path& path, const EncodeOptions& options);

// Quality: mpeg4 at a fixed quantizer (or a bitrate), x264/x265 at a CRF (or a bitrate) and a
// preset.
void set_encoder_quality(AVCodecContext* c, const std::filesystem::path& path,
                         const EncodeOptions& options, const char* enc_name);

}  // namespace dvs::video
