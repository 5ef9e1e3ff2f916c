#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace dvs::video {

// Metric math on 3x3 homographies (docs/architecture.md §7). H is normalized by H(2,2) first.

// Ratio of the two singular values of the upper-left 2x2 block, min/max: 1 = a similarity (no
// distortion), smaller = more shear or anisotropic scale. Singular values, not eigenvalues:
// eigenvalues of a rotation are complex and their magnitude ratio is always 1.
double homography_distortion(const cv::Matx33d& h);
// Isotropic scale of the 2x2 block, sqrt(|det|) (1 = same field of view).
double homography_scale(const cv::Matx33d& h);
// In-plane rotation angle of the 2x2 block, radians.
double homography_rotation(const cv::Matx33d& h);

// Fraction of the energy of a series (after removing its mean) in the lowest `bins` non-DC
// frequency bins of its one-sided DFT, over all non-DC energy. 1 = only slow motion. A series too
// short to have `bins` + 1 bins returns NaN.
double low_frequency_energy_ratio(const std::vector<double>& series, int bins = 5);

struct StabilityScore {
  double translation = 0.0;  // mean of the x and y translation ratios
  double rotation = 0.0;
  double combined = 0.0;  // mean of translation and rotation
};

// Stability of a sequence from the homographies between consecutive output frames (frame k to
// frame k+1): they are chained into the path P_k = H_k ... H_0 and the low-frequency energy ratio
// is taken over P's translation (x, y) and rotation angle series.
StabilityScore stability_from_pairs(const std::vector<cv::Matx33d>& consecutive);

}  // namespace dvs::video
