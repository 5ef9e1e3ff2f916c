// Video I/O through FFmpeg's libraries: timestamps (variable frame rate), audio and metadata
// copy, the rotation tag, 10-bit, HEVC, image sequences. Clips are made here (av_test_clip.hpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "av_test_clip.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "test_util.hpp"

// libx265 3.5 leaks a few small blocks per encoder (x265::FrameFilter::init, freed by nothing in
// x265_encoder_close): not ours to fix; LeakSanitizer is told to skip that library only.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libx265.so\n";
}

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

testing::TestClip vfr_clip(int n = 12) {
  testing::TestClip c;
  std::int64_t t = 0;
  for (int i = 0; i < n; ++i) {
    c.frames.push_back(testing::textured_image({96, 64}, 10 + i));
    c.t_ms.push_back(t);
    t += i == 5 ? 450 : (i % 2 ? 33 : 17);  // one 450 ms gap, alternating 17 / 33 ms
  }
  return c;
}

TEST(FrameTimes, VariableFrameRateIsReadFromThePacketTimestamps) {
  const auto dir = testing::scratch("av_vfr");
  const testing::TestClip c = vfr_clip();
  write_test_clip(dir / "vfr.mp4", c);
  const std::vector<std::int64_t> ns = read_frame_times_ns(dir / "vfr.mp4");
  ASSERT_EQ(ns.size(), c.t_ms.size());
  for (std::size_t i = 0; i < ns.size(); ++i) {
    EXPECT_EQ(ns[i], c.t_ms[i] * 1000000) << i;
  }
  // The decoder reports the same times.
  VideoReader r(dir / "vfr.mp4");
  cv::Mat f;
  std::size_t i = 0;
  while (r.read(f)) {
    ASSERT_LT(i, ns.size());
    EXPECT_EQ(r.pts_ns(), ns[i]) << i;
    ++i;
  }
  EXPECT_EQ(i, ns.size());
  fs::remove_all(dir);
}

TEST(FrameTimes, MissingFileNamesIt) {
  try {
    read_frame_times_ns("/nonexistent/v.mp4");
    FAIL();
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/v.mp4"), std::string::npos) << e.what();
  }
}

TEST(VideoWriter, KeepsTimestampsAudioMetadataAndRotationOfTheSource) {
  const auto dir = testing::scratch("av_copy");
  testing::TestClip c = vfr_clip();
  c.audio_s = 1.0;
  c.rotation_deg = 90;
  write_test_clip(dir / "in.mp4", c);
  const VideoInfo in_info = probe_video(dir / "in.mp4");
  EXPECT_EQ(in_info.rotation_deg, 90);
  EXPECT_EQ(in_info.audio_streams, 1);
  EXPECT_EQ(in_info.width, 96);  // as stored, not turned
  EXPECT_EQ(in_info.height, 64);

  EncodeOptions eo;
  eo.copy_from = dir / "in.mp4";
  eo.layout = PixelLayout::kI420;
  {
    ReadOptions ro;
    ro.layout = PixelLayout::kI420;
    VideoReader r(dir / "in.mp4", ro);
    VideoWriter w(dir / "out.mp4", {96, 64}, r.info().fps, eo);
    EXPECT_EQ(w.copied_streams(), 1);
    cv::Mat f;
    while (r.read(f)) {
      ASSERT_EQ(f.type(), CV_8UC1);
      ASSERT_EQ(f.rows, 96);
      w.write(f, r.pts_ns());
    }
    w.close();
  }
  const VideoInfo out_info = probe_video(dir / "out.mp4");
  EXPECT_EQ(out_info.codec_name, "h264");
  EXPECT_EQ(out_info.rotation_deg, 90);
  EXPECT_EQ(out_info.audio_streams, 1);
  EXPECT_EQ(read_frame_times_ns(dir / "out.mp4"), read_frame_times_ns(dir / "in.mp4"));
  const auto a = testing::stream_spans(dir / "in.mp4");
  const auto b = testing::stream_spans(dir / "out.mp4");
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1].type, AVMEDIA_TYPE_AUDIO);
  EXPECT_EQ(b[1].packets, a[1].packets);  // every audio packet, untouched
  EXPECT_NEAR(b[1].end_s - b[1].start_s, a[1].end_s - a[1].start_s, 1e-3);
  fs::remove_all(dir);
}

TEST(VideoWriter, TenBitInGivesTenBitOut) {
  const auto dir = testing::scratch("av_10bit");
  {
    EncodeOptions eo;
    eo.pix_fmt = "yuv420p10le";
    VideoWriter w(dir / "deep.mkv", {64, 48}, 25.0, eo);
    for (int i = 0; i < 5; ++i)
      w.write(testing::textured_image({64, 48}, 3 + i));
    w.close();
  }
  const VideoInfo info = probe_video(dir / "deep.mkv");
  EXPECT_EQ(info.bit_depth, 10);
  ReadOptions ro;
  ro.layout = PixelLayout::kI420;
  ro.keep_depth = true;
  VideoReader r(dir / "deep.mkv", ro);
  EXPECT_EQ(r.sample_bits(), 10);
  EncodeOptions eo;
  eo.layout = PixelLayout::kI420;
  eo.pix_fmt = "yuv420p10le";
  eo.copy_from = dir / "deep.mkv";
  VideoWriter w(dir / "copy.mkv", {64, 48}, 25.0, eo);
  cv::Mat f;
  double max_value = 0;
  while (r.read(f)) {
    ASSERT_EQ(f.type(), CV_16UC1);
    double lo = 0, hi = 0;
    cv::minMaxLoc(f, &lo, &hi);
    max_value = std::max(max_value, hi);
    w.write(f, r.pts_ns());
  }
  w.close();
  EXPECT_GT(max_value, 255.0);  // the samples are 10-bit, not 8-bit scaled
  EXPECT_LE(max_value, 1023.0);
  EXPECT_EQ(probe_video(dir / "copy.mkv").bit_depth, 10);
  EXPECT_EQ(probe_video(dir / "copy.mkv").pix_fmt, "yuv420p10le");
  fs::remove_all(dir);
}

// VideoWriter hands aligned I420 frames to libx264 / libx265 without copying them. The caller
// may reuse its buffer as soon as write() returns: each frame must come out as it was at its
// write(), not as the buffer was later. One buffer is rewritten for every frame and scribbled
// over after each write; 128x64 takes the no-copy path (64-byte aligned planes and lines), 96x64
// the copy (48-byte chroma lines), mpeg4 always the copy.
TEST(VideoWriter, ReusedI420BuffersAreEncodedAsTheyWereAtWrite) {
  const auto dir = testing::scratch("av_reuse");
  for (const Codec codec : {Codec::kH264, Codec::kHevc, Codec::kMp4v}) {
    for (const cv::Size size : {cv::Size(128, 64), cv::Size(96, 64)}) {
      EncodeOptions eo;
      eo.codec = codec;
      eo.layout = PixelLayout::kI420;
      eo.preset = codec == Codec::kMp4v ? "" : "ultrafast";
      eo.crf = codec == Codec::kMp4v ? -1 : 10;
      const fs::path out = dir / (std::to_string(size.width) + ".mkv");
      std::vector<cv::Mat> sent;
      {
        VideoWriter w(out, size, 25.0, eo);
        cv::Mat buffer;
        for (int i = 0; i < 8; ++i) {
          cv::cvtColor(testing::textured_image(size, 20 + i), buffer, cv::COLOR_BGR2YUV_I420);
          sent.push_back(buffer.clone());
          w.write(buffer);
          ASSERT_EQ(buffer.u->refcount, 1) << "the writer still holds the caller's buffer";
          buffer.setTo(cv::Scalar(i % 2 ? 0 : 255));
        }
        w.close();
      }
      ReadOptions ro;
      ro.layout = PixelLayout::kI420;
      VideoReader r(out, ro);
      cv::Mat got;
      for (std::size_t i = 0; i < sent.size(); ++i) {
        ASSERT_TRUE(r.read(got)) << "frame " << i;
        EXPECT_GT(cv::PSNR(got, sent[i]), 30.0)
            << "codec " << static_cast<int>(codec) << ", " << size << ", frame " << i;
      }
      EXPECT_FALSE(r.read(got));
    }
  }
  fs::remove_all(dir);
}

TEST(VideoWriter, HevcAndBitrateAndPresetsWork) {
  const auto dir = testing::scratch("av_hevc");
  EncodeOptions eo;
  eo.codec = Codec::kHevc;
  eo.preset = "ultrafast";
  eo.bitrate = 200000;
  {
    VideoWriter w(dir / "h.mp4", {64, 48}, 30.0, eo);
    for (int i = 0; i < 4; ++i)
      w.write(testing::textured_image({64, 48}, i));
    w.close();
    EXPECT_EQ(w.fourcc(), "libx265");
  }
  const VideoInfo info = probe_video(dir / "h.mp4");
  EXPECT_EQ(info.codec_name, "hevc");
  EXPECT_EQ(info.codec, "hvc1");
  EXPECT_EQ(info.frame_count, 4);
  eo.codec = Codec::kH264;
  eo.preset = "no-such-preset";
  EXPECT_THROW(VideoWriter(dir / "bad.mp4", {64, 48}, 30.0, eo), VideoError);
  EXPECT_FALSE(fs::exists(dir / "bad.mp4"));
  // mp4v has neither: a CRF or a preset given with it is refused, not ignored (issue 32).
  for (const auto& [crf, preset] : {std::pair<int, const char*>{20, ""}, {-1, "slow"}}) {
    EncodeOptions mp4v;
    mp4v.codec = Codec::kMp4v;
    mp4v.crf = crf;
    mp4v.preset = preset;
    try {
      check_video_output(dir / "m.mp4", mp4v);
      ADD_FAILURE() << "crf " << crf << ", preset '" << preset << "' accepted for mp4v";
    } catch (const VideoError& e) {
      EXPECT_NE(std::string(e.what()).find("does not apply to the mp4v encoder"), std::string::npos)
          << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(VideoWriter, ErrorsNameTheCause) {
  const auto dir = testing::scratch("av_errors");
  auto message = [&](const fs::path& p) {
    try {
      VideoWriter w(p, {32, 32}, 30.0, Codec::kH264);
    } catch (const std::runtime_error& e) {  // VideoError or core::OutputError
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "nofolder" / "a.mp4").find("no such folder"), std::string::npos);
  EXPECT_NE(message(dir / "a.xyz").find("unknown video container"), std::string::npos);
  EXPECT_NE(message(dir / "noext").find("no extension"), std::string::npos);
  fs::create_directories(dir / "d.mp4");
  EXPECT_NE(message(dir / "d.mp4").find("is a folder"), std::string::npos);
  std::ofstream(dir / "file") << "x";
  EXPECT_NE(message(dir / "file" / "a.mp4").find("not a folder"), std::string::npos);
  // Nothing left behind by any of them.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    files += e.path().filename().string().rfind(".", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(files, 0);
  fs::remove_all(dir);
}

// read_planes gives the frames read() gives, sample for sample and with the same times: from the
// decoder's own buffers (8-bit H.264; 10-bit kept deep) and through a conversion (10-bit to
// 8-bit, an image sequence). Every frame is held until the end and compared only after its reader
// is gone, so the planes' owner must keep the decoder's memory alive and the decoder must not
// reuse a held buffer.
TEST(VideoReader, PlanesAreTheFramesReadGives) {
  const auto dir = testing::scratch("av_planes");
  const cv::Size size(96, 64);
  std::vector<fs::path> images;
  for (int i = 0; i < 10; ++i) {
    images.push_back(dir / ("f" + std::to_string(i) + ".png"));
    cv::imwrite(images.back().string(), testing::textured_image(size, 60 + i));
  }
  for (const std::string pix_fmt : {"yuv420p", "yuv420p10le"}) {
    EncodeOptions eo;
    eo.pix_fmt = pix_fmt;
    VideoWriter w(dir / (pix_fmt + ".mkv"), size, 25.0, eo);
    for (const fs::path& f : images)
      w.write(cv::imread(f.string()));
    w.close();
  }
  struct Case {
    VideoSource source;
    bool keep_depth;
  };
  const Case cases[] = {{VideoSource(dir / "yuv420p.mkv"), false},
                        {VideoSource(dir / "yuv420p10le.mkv"), true},
                        {VideoSource(dir / "yuv420p10le.mkv"), false},
                        {VideoSource::image_sequence(images, 25.0), false}};
  for (const Case& c : cases) {
    ReadOptions ro;
    ro.layout = PixelLayout::kI420;
    ro.keep_depth = c.keep_depth;
    std::vector<cv::Mat> whole;
    std::vector<std::int64_t> whole_t;
    {
      VideoReader r(c.source, ro);
      cv::Mat f;
      while (r.read(f)) {
        whole.push_back(f.clone());
        whole_t.push_back(r.pts_ns());
      }
    }
    std::vector<I420Planes> held;
    std::vector<std::int64_t> held_t;
    {
      VideoReader r(c.source, ro);
      I420Planes p;
      while (r.read_planes(p)) {
        held.push_back(p);
        held_t.push_back(r.pts_ns());
      }
    }
    const std::string what = c.source.describe() + (c.keep_depth ? ", deep" : "");
    ASSERT_EQ(held.size(), whole.size()) << what;
    ASSERT_EQ(whole.size(), images.size()) << what;
    EXPECT_EQ(held_t, whole_t) << what;
    for (std::size_t i = 0; i < held.size(); ++i) {
      const I420Planes want = i420_planes_of(whole[i], size);
      ASSERT_EQ(held[i].y.type(), want.y.type()) << what;
      EXPECT_EQ(cv::norm(held[i].y, want.y, cv::NORM_INF), 0.0) << what << ", frame " << i;
      EXPECT_EQ(cv::norm(held[i].u, want.u, cv::NORM_INF), 0.0) << what << ", frame " << i;
      EXPECT_EQ(cv::norm(held[i].v, want.v, cv::NORM_INF), 0.0) << what << ", frame " << i;
    }
  }
  VideoReader bgr(VideoSource(dir / "yuv420p.mkv"));
  I420Planes p;
  EXPECT_THROW(bgr.read_planes(p), std::logic_error);
  fs::remove_all(dir);
}

TEST(VideoReader, OneDecoderThreadReadsWhatFfmpegsThreadsRead) {
  const auto dir = testing::scratch("av_decoder_threads");
  const cv::Size size(96, 64);
  EncodeOptions eo;
  eo.codec = Codec::kH264;
  {
    VideoWriter w(dir / "clip.mp4", size, 25.0, eo);
    for (int i = 0; i < 20; ++i)
      w.write(testing::textured_image(size, 30 + i));
    w.close();
  }
  std::vector<std::vector<cv::Mat>> runs;
  for (const int threads : {0, 1, 3}) {
    ReadOptions ro;
    ro.layout = PixelLayout::kI420;
    ro.decoder_threads = threads;
    VideoReader r(VideoSource(dir / "clip.mp4"), ro);
    runs.emplace_back();
    cv::Mat f;
    while (r.read(f))
      runs.back().push_back(f.clone());
  }
  ASSERT_EQ(runs[0].size(), 20u);
  for (std::size_t t = 1; t < runs.size(); ++t) {
    ASSERT_EQ(runs[t].size(), runs[0].size()) << "run " << t;
    for (std::size_t k = 0; k < runs[0].size(); ++k)
      EXPECT_EQ(cv::norm(runs[t][k], runs[0][k], cv::NORM_INF), 0.0)
          << "run " << t << ", frame " << k;
  }
  fs::remove_all(dir);
}

TEST(VideoReader, ImageSequenceAtItsNominalRate) {
  const auto dir = testing::scratch("av_images");
  std::vector<fs::path> files;
  for (int i = 0; i < 4; ++i) {
    files.push_back(dir / ("f" + std::to_string(i) + ".png"));
    cv::imwrite(files.back().string(), testing::textured_image({40, 30}, 50 + i));
  }
  const VideoSource src = VideoSource::image_sequence(files, 25.0);
  EXPECT_NE(src.describe().find("4 images"), std::string::npos);
  ReadOptions ro;
  ro.layout = PixelLayout::kI420;
  VideoReader r(src, ro);
  EXPECT_EQ(r.info().width, 40);
  EXPECT_EQ(r.info().frame_count, 4);
  cv::Mat f;
  int n = 0;
  while (r.read(f)) {
    EXPECT_EQ(f.rows, 45);
    EXPECT_EQ(r.pts_ns(), n * 40000000LL);
    ++n;
  }
  EXPECT_EQ(n, 4);
  fs::remove(files[2]);
  VideoReader r2(src);
  EXPECT_TRUE(r2.read(f));
  EXPECT_TRUE(r2.read(f));
  try {
    r2.read(f);
    FAIL();
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("f2.png"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
