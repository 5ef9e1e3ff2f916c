// Private: moving I420 pictures between cv::Mat and FFmpeg's frames, shared by the reader,
// the BGR converter and the writer.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "io/av_util.hpp"

namespace dvs::video::av {

// The swscale colour space for a stream's colour space (swscale's default for the others).
int sws_colorspace(AVColorSpace spc);

// Y, U, V plane pointers / line sizes of an I420 Mat (see PixelLayout::kI420).
void i420_planes(cv::Mat& m, int w, int h, std::uint8_t* data[4], int linesize[4]);

void copy_plane(const std::uint8_t* src, int src_step, std::uint8_t* dst, int dst_step, int bytes,
                int rows);

// Points `f` at the planes of `m` (a continuous I420 Mat) without copying them. The frame owns a
// reference to `m`'s data, released when the encoder lets go of the frame. False (and `f`
// untouched) when a plane or line is not aligned as FFmpeg's own buffers are, since FFmpeg's
// SIMD code may assume that alignment.
bool wrap_i420(const cv::Mat& m, int w, int h, AVPixelFormat fmt, AVFrame* f);

}  // namespace dvs::video::av
