// The decoder's huge-page frame pool against FFmpeg's own get_buffer2: the same decoded samples
// for every format dvs writes (sizes that are not a multiple of the macroblock, 8- and 10-bit,
// H.264 and MPEG-4), and frames that stay valid after the decoder and its pool are gone.
#include <gtest/gtest.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
}

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "av_util.hpp"
#include "decoder_frame_pool.hpp"
#include "dvs/video/video_io.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

// Every frame of `path`'s video, decoded with FFmpeg's default buffers or with the pool.
std::vector<av::Frame> decode_all(const fs::path& path, bool pooled) {
  std::size_t mapped = 0;
  AVFormatContext* fmt = nullptr;
  EXPECT_EQ(avformat_open_input(&fmt, path.c_str(), nullptr, nullptr), 0) << path;
  EXPECT_GE(avformat_find_stream_info(fmt, nullptr), 0);
  const int vi = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  const AVCodec* codec = avcodec_find_decoder(fmt->streams[vi]->codecpar->codec_id);
  std::optional<av::DecoderFramePool> pool;
  AVCodecContext* dec = avcodec_alloc_context3(codec);
  avcodec_parameters_to_context(dec, fmt->streams[vi]->codecpar);
  dec->thread_count = 2;  // frame threads call get_buffer2 from their own threads
  if (pooled) {
    pool.emplace();
    pool->install(dec);
  }
  EXPECT_EQ(avcodec_open2(dec, codec, nullptr), 0);
  std::vector<av::Frame> frames;
  AVPacket* pkt = av_packet_alloc();
  auto receive = [&] {
    for (;;) {
      av::Frame f = av::make_frame();
      if (avcodec_receive_frame(dec, f.get()) < 0)
        return;
      frames.push_back(std::move(f));
    }
  };
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == vi) {
      EXPECT_EQ(avcodec_send_packet(dec, pkt), 0);
      receive();
    }
    av_packet_unref(pkt);
  }
  avcodec_send_packet(dec, nullptr);
  receive();
  av_packet_free(&pkt);
  avcodec_free_context(&dec);
  avformat_close_input(&fmt);
  if (pool)
    mapped = pool->buffers_mapped();
  pool.reset();  // the frames must outlive it
  EXPECT_EQ(mapped > 0, pooled) << path;
  return frames;
}

// The visible samples of plane `i`, row by row.
std::vector<std::uint8_t> plane_bytes(const AVFrame* f, int i) {
  const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
  const int bytes = (d->comp[0].depth + 7) / 8;
  const int w = i == 0 ? f->width : AV_CEIL_RSHIFT(f->width, d->log2_chroma_w);
  const int h = i == 0 ? f->height : AV_CEIL_RSHIFT(f->height, d->log2_chroma_h);
  std::vector<std::uint8_t> out;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = f->data[i] + static_cast<std::ptrdiff_t>(y) * f->linesize[i];
    out.insert(out.end(), row, row + static_cast<std::ptrdiff_t>(w) * bytes);
  }
  return out;
}

TEST(DecoderFramePool, FramesEqualFfmpegsOwnBuffersAndOutliveThePool) {
  const auto dir = testing::scratch("decoder_frame_pool");
  struct Case {
    const char* name;
    cv::Size size;
    Codec codec;
    const char* pix_fmt;
  };
  const Case cases[] = {{"h264.mp4", {96, 64}, Codec::kH264, "yuv420p"},
                        {"h264_odd.mp4", {98, 66}, Codec::kH264, "yuv420p"},
                        {"h264_10bit.mkv", {96, 64}, Codec::kH264, "yuv420p10le"},
                        {"mpeg4.mp4", {98, 66}, Codec::kMp4v, "yuv420p"}};
  for (const Case& c : cases) {
    EncodeOptions eo;
    eo.codec = c.codec;
    eo.pix_fmt = c.pix_fmt;
    {
      VideoWriter w(dir / c.name, c.size, 25.0, eo);
      for (int i = 0; i < 12; ++i)
        w.write(testing::textured_image(c.size, 80 + i));
      w.close();
    }
    const std::vector<av::Frame> plain = decode_all(dir / c.name, false);
    const std::vector<av::Frame> pooled = decode_all(dir / c.name, true);
    ASSERT_EQ(plain.size(), 12u) << c.name;
    ASSERT_EQ(pooled.size(), plain.size()) << c.name;
    for (std::size_t k = 0; k < plain.size(); ++k) {
      ASSERT_EQ(pooled[k]->format, plain[k]->format) << c.name;
      ASSERT_EQ(pooled[k]->width, c.size.width) << c.name;
      ASSERT_EQ(pooled[k]->height, c.size.height) << c.name;
      // The pool's lines are 64-byte aligned (the no-copy encode path relies on it).
      EXPECT_EQ(pooled[k]->linesize[0] % 64, 0) << c.name;
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pooled[k]->data[0]) % 64, 0u) << c.name;
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(plane_bytes(pooled[k].get(), i), plane_bytes(plain[k].get(), i))
            << c.name << ", frame " << k << ", plane " << i;
      }
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
