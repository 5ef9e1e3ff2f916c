// Image files through FFmpeg (image_codec.hpp) against OpenCV's codecs, which dvs_video no
// longer loads: lossless formats sample for sample, JPEG within decoder rounding, EXIF
// orientation turned as cv::imread turns it, and errors that name the file.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "dvs/video/video_probe.hpp"
#include "image_codec.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A JPEG of `img` with an EXIF APP1 segment holding only the orientation tag, inserted after
// the start-of-image marker (big-endian TIFF header, one IFD entry).
std::string jpeg_with_orientation(const cv::Mat& img, int orientation) {
  std::vector<uchar> jpg;
  cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
  const unsigned char tiff[] = {'M',  'M',
                                0,    42,
                                0,    0,
                                0,    8,  // header, IFD at offset 8
                                0,    1,  // one entry:
                                0x01, 0x12,
                                0,    3,
                                0,    0,
                                0,    1,  // Orientation, SHORT, count 1
                                0,    static_cast<unsigned char>(orientation),
                                0,    0,
                                0,    0,
                                0,    0};  // no next IFD
  const unsigned char exif[] = {'E', 'x', 'i', 'f', 0, 0};
  const std::size_t length = 2 + sizeof exif + sizeof tiff;
  std::vector<uchar> out(jpg.begin(), jpg.begin() + 2);  // start of image
  out.insert(out.end(),
             {0xff, 0xe1, static_cast<uchar>(length >> 8), static_cast<uchar>(length & 0xff)});
  out.insert(out.end(), std::begin(exif), std::end(exif));
  out.insert(out.end(), std::begin(tiff), std::end(tiff));
  out.insert(out.end(), jpg.begin() + 2, jpg.end());
  return {out.begin(), out.end()};
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d.reshape(1))[0];
}

TEST(ImageCodec, LosslessFilesReadAsOpenCvReadsThem) {
  const auto dir = testing::scratch("image_codec_lossless");
  const cv::Mat img = testing::textured_image({97, 61}, 3);  // odd sides
  cv::Mat gray, bgra;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(img, bgra, cv::COLOR_BGR2BGRA);
  const std::pair<std::string, cv::Mat> cases[] = {
      {"rgb.png", img}, {"gray.png", gray}, {"alpha.png", bgra}, {"rgb.bmp", img}};
  for (const auto& [name, pixels] : cases) {
    cv::imwrite((dir / name).string(), pixels);
    const cv::Mat ours = read_image_bgr(dir / name);
    const cv::Mat theirs = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(ours.type(), CV_8UC3) << name;
    ASSERT_EQ(ours.size(), theirs.size()) << name;
    EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0) << name;
  }
  // A '%' is part of the name, not an image2 frame pattern.
  cv::imwrite((dir / "100%.png").string(), img);
  EXPECT_EQ(cv::norm(read_image_bgr(dir / "100%.png"), img, cv::NORM_INF), 0.0);
  fs::remove_all(dir);
}

TEST(ImageCodec, JpegIsOpenCvsWithinDecoderRoundingAndTurnedByItsExifOrientation) {
  const auto dir = testing::scratch("image_codec_jpeg");
  const cv::Mat img = testing::textured_image({96, 64}, 5);
  for (int orientation = 1; orientation <= 8; ++orientation) {
    const fs::path p = dir / cv::format("o%d.jpg", orientation);
    write_bytes(p, jpeg_with_orientation(img, orientation));
    const cv::Mat ours = read_image_bgr(p);
    const cv::Mat theirs = cv::imread(p.string(), cv::IMREAD_COLOR);
    ASSERT_EQ(ours.size(), theirs.size()) << "orientation " << orientation;
    // Two IDCTs and chroma upsamplers: a level or two apart, never a different picture.
    EXPECT_LT(mean_abs_diff(ours, theirs), 2.0) << "orientation " << orientation;
    if (orientation >= 5) {
      EXPECT_EQ(ours.size(), cv::Size(64, 96)) << "orientation " << orientation;
    }
  }
  // The turn itself, against the stored pixels: tag 6 is a quarter turn clockwise.
  const cv::Mat stored = read_image_bgr(dir / "o1.jpg");
  cv::Mat turned;
  cv::rotate(stored, turned, cv::ROTATE_90_CLOCKWISE);
  EXPECT_EQ(cv::norm(read_image_bgr(dir / "o6.jpg"), turned, cv::NORM_INF), 0.0);
  fs::remove_all(dir);
}

TEST(ImageCodec, PngBytesDecodeToTheImage) {
  const cv::Mat img = testing::textured_image({64, 64}, 9)(cv::Rect(0, 0, 33, 17)).clone();
  const std::string bytes = write_png_bytes(img);
  const std::vector<uchar> buf(bytes.begin(), bytes.end());
  const cv::Mat back = cv::imdecode(buf, cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  EXPECT_TRUE(is_png_path("plot.PNG"));
  EXPECT_FALSE(is_png_path("plot.jpg"));
  EXPECT_FALSE(is_png_path("plot"));
}

TEST(ImageCodec, ErrorsNameTheFileAndTheCause) {
  const auto dir = testing::scratch("image_codec_errors");
  write_bytes(dir / "text.png", "not an image at all");
  cv::imwrite((dir / "whole.png").string(), testing::textured_image({64, 48}, 2));
  const std::string png = read_bytes(dir / "whole.png");
  write_bytes(dir / "cut.png", png.substr(0, png.size() / 2));
  const std::string jpg = jpeg_with_orientation(testing::textured_image({64, 48}, 2), 1);
  write_bytes(dir / "cut.jpg", jpg.substr(0, jpg.size() / 2));
  const std::pair<fs::path, std::string> cases[] = {
      {dir / "missing.png", "no such image file"},
      {dir, "is a folder"},
      {dir / "text.png", "cannot be read as an image"},
      {dir / "cut.png", "cannot be read as an image"},
      {dir / "cut.jpg", "cannot be read as an image"}};
  for (const auto& [path, cause] : cases) {
    try {
      read_image_bgr(path);
      ADD_FAILURE() << path << " was read";
    } catch (const VideoError& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(cause), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
