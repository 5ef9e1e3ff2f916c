#pragma once

#include <filesystem>
#include <vector>

#include "dvs/video/video_io.hpp"

namespace dvs::video {

// The shake a viewer sees, measured from the pictures alone: corners tracked (KLT, checked
// forward-backward) between consecutive frames, a similarity fitted to each pair (RANSAC), and
// the motion of the frame's centre and its four corners under it. High frequency = that motion
// minus its own Gaussian low-pass (sigma lowpass_sigma_s), i.e. what is left once the intended
// pan is taken out.
struct ImageMotionOptions {
  int analysis_width = 640;       // frames are scaled to this width first (never up)
  double lowpass_sigma_s = 0.25;  // the intended-motion low-pass
  int max_corners = 300;
  // Pixels are divided by this: a stabilizer's output zoomed by z magnifies motion by z, so
  // pass z to compare it with its input at equal scale.
  double pixel_scale = 1.0;
  long max_frames = -1;
};

struct ImageMotion {
  long pairs = 0;          // consecutive frame pairs measured
  long failed_pairs = 0;   // too few tracks to fit (counted as zero motion, excluded from stats)
  double hf_rms_px = 0.0;  // RMS of the high-frequency motion over the 5 points and all pairs
  double median_px = 0.0;  // median per-pair motion (mean over the 5 points), low-pass included
  std::vector<double> per_pair_px;  // mean motion of the 5 points, per pair
};

// Throws VideoError when the source cannot be read or has fewer than 3 frames.
ImageMotion measure_image_motion(const VideoSource& video, const ImageMotionOptions& options = {});

}  // namespace dvs::video
