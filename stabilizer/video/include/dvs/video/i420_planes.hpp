#pragma once

#include <memory>
#include <opencv2/core.hpp>

// A 4:2:0 frame as three plane views, each with its own row step, so that a decoder's frame can be
// used where it lies instead of being copied into one continuous kI420 Mat.
namespace dvs::video {

struct I420Planes {
  cv::Mat y, u, v;  // CV_8UC1 or CV_16UC1: luma w x h, chroma (w/2) x (h/2)
  // Keeps the viewed memory alive when nothing else does (the decoder's frame for
  // VideoReader::read_planes); empty for views of a Mat the caller keeps.
  std::shared_ptr<const void> owner;
};

// Views of the planes of a continuous kI420 Mat (see PixelLayout::kI420) of luma size `size`;
// writing through them writes `m`. No owner: `m` must outlive them.
I420Planes i420_planes_of(const cv::Mat& m, cv::Size size);

}  // namespace dvs::video
