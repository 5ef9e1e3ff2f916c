#include "io/encoder_choice.hpp"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <stdexcept>
#include <string>

namespace dvs::video {

namespace fs = std::filesystem;

Codec parse_codec(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "mp4v" || lower == "mpeg4") {
    return Codec::kMp4v;
  }
  if (lower == "h264" || lower == "avc1" || lower == "avc" || lower == "x264" ||
      lower == "libx264") {
    return Codec::kH264;
  }
  if (lower == "hevc" || lower == "h265" || lower == "x265" || lower == "libx265" ||
      lower == "hvc1") {
    return Codec::kHevc;
  }
  throw std::invalid_argument("unknown codec '" + name + "' (expected h264, hevc or mp4v)");
}

std::string codec_name(Codec codec) {
  switch (codec) {
    case Codec::kMp4v:
      return "mp4v";
    case Codec::kH264:
      return "h264";
    case Codec::kHevc:
      return "hevc";
  }
  return "?";
}

namespace {

const char* encoder_for(Codec c) {
  switch (c) {
    case Codec::kMp4v:
      return "mpeg4";
    case Codec::kH264:
      return "libx264";
    case Codec::kHevc:
      return "libx265";
  }
  return "";
}

const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",   "fast",
                                "medium",    "slow",      "slower",   "veryslow", "placebo"};

}  // namespace

EncoderChoice choose_encoder(const fs::path& path, const EncodeOptions& options) {
  av::quiet_logs();
  core::check_output_target(path, options.overwrite);
  EncoderChoice c;
  if (path.extension().empty()) {
    throw VideoError(path.string() +
                     ": no extension to choose the container by (e.g. .mp4, .mov, .mkv)");
  }
  c.ofmt = av_guess_format(nullptr, path.filename().c_str(), nullptr);
  if (!c.ofmt || c.ofmt->video_codec == AV_CODEC_ID_NONE) {
    throw VideoError(path.string() + ": unknown video container for the extension '" +
                     path.extension().string() + "' (use .mp4, .mov, .mkv)");
  }
  const char* enc_name = encoder_for(options.codec);
  c.codec = avcodec_find_encoder_by_name(enc_name);
  if (!c.codec) {
    throw VideoError(path.string() + ": encoder " + std::string(enc_name) +
                     " is missing from this FFmpeg build (codec " + codec_name(options.codec) +
                     ")");
  }
  if (avformat_query_codec(c.ofmt, c.codec->id, FF_COMPLIANCE_NORMAL) == 0) {
    throw VideoError(path.string() + ": the " + c.ofmt->name + " container cannot hold " +
                     codec_name(options.codec) + " video");
  }
  const std::string want = options.pix_fmt.empty() ? std::string("yuv420p") : options.pix_fmt;
  c.pix_fmt = av_get_pix_fmt(want.c_str());
  if (c.pix_fmt != AV_PIX_FMT_YUV420P && c.pix_fmt != AV_PIX_FMT_YUV420P10LE) {
    throw VideoError(path.string() + ": pixel format '" + want +
                     "' is not supported (yuv420p or yuv420p10le)");
  }
  bool supported = c.codec->pix_fmts == nullptr;
  for (const AVPixelFormat* p = c.codec->pix_fmts; p && *p != AV_PIX_FMT_NONE; ++p) {
    supported = supported || *p == c.pix_fmt;
  }
  if (!supported) {
    throw VideoError(path.string() + ": encoder " + enc_name + " cannot encode " + want);
  }
  if (options.codec == Codec::kMp4v && (!options.preset.empty() || options.crf >= 0)) {
    // MPEG-4 part 2 has a fixed quantiser or a bit rate: a CRF or preset would be ignored.
    throw VideoError(path.string() + ": " +
                     (options.crf >= 0 ? "a CRF (--crf " + std::to_string(options.crf) + ")"
                                       : "a preset (--preset " + options.preset + ")") +
                     " does not apply to the mp4v encoder (MPEG-4 part 2: a fixed quantiser, or "
                     "--bitrate); use --codec h264 or hevc, or drop it");
  }
  if (options.codec != Codec::kMp4v) {
    const std::string preset = options.preset.empty() ? std::string("veryfast") : options.preset;
    if (std::find(std::begin(kPresets), std::end(kPresets), preset) == std::end(kPresets)) {
      throw VideoError(path.string() + ": unknown " + enc_name + " preset '" + preset +
                       "' (ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, "
                       "veryslow, placebo)");
    }
  }
  if (options.crf > 51) {
    throw VideoError(path.string() + ": CRF must be 0..51, got " + std::to_string(options.crf));
  }
  return c;
}

void set_encoder_quality(AVCodecContext* c, const fs::path& path, const EncodeOptions& options,
                         const char* enc_name) {
  if (options.codec == Codec::kMp4v) {
    if (options.bitrate > 0) {
      c->bit_rate = options.bitrate;
    } else {
      c->flags |= AV_CODEC_FLAG_QSCALE;
      c->global_quality = FF_QP2LAMBDA * 3;
    }
    c->gop_size = 12;
  } else {
    const std::string preset = options.preset.empty() ? std::string("veryfast") : options.preset;
    if (av_opt_set(c->priv_data, "preset", preset.c_str(), 0) < 0) {
      throw VideoError(path.string() + ": " + enc_name + " has no preset '" + preset + "'");
    }
    if (options.bitrate > 0) {
      c->bit_rate = options.bitrate;
    } else {
      const int crf = options.crf >= 0 ? options.crf : (options.codec == Codec::kHevc ? 24 : 20);
      if (crf > 51) {
        throw VideoError(path.string() + ": --crf must be 0..51, got " + std::to_string(crf));
      }
      av_opt_set(c->priv_data, "crf", std::to_string(crf).c_str(), 0);
    }
    if (options.codec == Codec::kHevc) {
      av_opt_set(c->priv_data, "x265-params", "log-level=error", 0);
    }
  }
}

void check_video_output(const fs::path& path, const EncodeOptions& options) {
  choose_encoder(path, options);
}

std::string rotation_dropped_by(const fs::path& path, int rotation_deg) {
  if (rotation_deg == 0)
    return {};
  const AVOutputFormat* f = av_guess_format(nullptr, path.filename().c_str(), nullptr);
  if (!f)
    return {};
  // Of FFmpeg's muxers only the MOV family writes the display matrix (the track header's);
  // Matroska stores none in FFmpeg 5.1.
  const std::string name = f->name;
  for (const char* keeps : {"mov", "mp4", "ipod", "ismv", "3gp", "3g2", "psp", "f4v"}) {
    if (name == keeps)
      return {};
  }
  return path.string() + ": the " + name +
         " container does not keep the input's rotation tag (display matrix): players will show "
         "the frames as stored, unrotated; use .mp4 or .mov to keep it";
}

}  // namespace dvs::video
