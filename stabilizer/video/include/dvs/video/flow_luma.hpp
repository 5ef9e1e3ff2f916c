#pragma once

#include <opencv2/core.hpp>

// The gray image DIS works on, taken straight from a decoded frame's luma plane: a box filter
// down to the flow size and a map from the stream's black..white levels to 0..255, in one pass.
// It replaces a 4:2:0 -> BGR conversion of the whole frame followed by BGR -> gray, which reads
// the same luma (the BT.601 grey weights sum the colour back to Y) at several times the cost.
namespace dvs::video {

// How the samples of a luma plane are coded.
struct LumaFormat {
  int bits = 8;             // 8..16 bits per sample (CV_8UC1 for 8, CV_16UC1 above)
  bool full_range = false;  // full (JPEG) range: black 0; else limited: black 16, white 235 (x4
                            // per 2 extra bits)
};

// `y` (a luma plane, rows x cols, CV_8UC1 or CV_16UC1 in `format`) to `gray` (CV_8UC1 of
// `size`): each output pixel is the mean of the plane over its area (samples it covers in part
// weighted by the part), mapped to full range and rounded once. Any size up to the plane's equals
// flow_luma_reference bit for bit; a size larger than the plane in some axis goes through
// cv::resize at the plane's depth first.
void flow_luma(const cv::Mat& y, LumaFormat format, cv::Size size, cv::Mat& gray);

// The plain form of flow_luma for sizes up to the plane's: every sample's area overlap with each
// output pixel, summed and mapped in double precision. For tests.
void flow_luma_reference(const cv::Mat& y, LumaFormat format, cv::Size size, cv::Mat& gray);

}  // namespace dvs::video
