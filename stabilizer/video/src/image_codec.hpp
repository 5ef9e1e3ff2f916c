// Image files through FFmpeg's decoders and encoders, so that the run path loads no OpenCV
// image codecs: libopencv_imgcodecs brings about 80 more shared libraries (GDAL and its
// formats), about 95 ms of every dvs_run start on this project's machines, for the image
// sequences and the plot alone.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace dvs::video {

// The image at `path` as 8-bit BGR (alpha dropped, deeper samples scaled to 8 bits), turned
// upright by its EXIF orientation as cv::imread turns it. Throws VideoError naming the file:
// missing, unreadable, or not an image FFmpeg decodes.
cv::Mat read_image_bgr(const std::filesystem::path& path);

// Whether `path`'s extension (any case) is .png, the one format write_png_bytes writes.
bool is_png_path(const std::filesystem::path& path);

// The bytes of a PNG file holding `bgr` (8-bit, 3 channels).
std::string write_png_bytes(const cv::Mat& bgr);

}  // namespace dvs::video
