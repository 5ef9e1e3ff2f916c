#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <vector>

// The network's flow input straight from DIS's finest level. DIS ends by scaling its finest
// flow (a quarter of the working size at the ultrafast preset) up to the working size, bilinear
// and times 2^shift, and model::flow_input then takes block means of that back down to the model
// size: two full-size passes over 2 x 1 MB of floats per frame for a few thousand outputs. Both
// steps are linear and separable, so each output is one small weighted sum of finest-level
// samples, with the weights of the two steps folded together once.
namespace dvs::video {

class CoarseFlowInput {
 public:
  // `coarse`: the finest level's flow size; `working`: the size DIS would scale it to (each side
  // 2^shift times coarse's, up to rounding); `model`: the network's flow input size (working's
  // sides are multiples of it, as flow_input needs).
  CoarseFlowInput(cv::Size coarse, cv::Size working, cv::Size model, int shift);

  // The [4][h][w] input (forward u, v, backward u, v; divided by the working width and height,
  // as flow_input scales it) from the two CV_32FC2 coarse flows, in finest-level pixels. Non-finite
  // samples count as 0, as flow_input counts them.
  void apply(const cv::Mat& forward, const cv::Mat& backward, std::span<float> out) const;

  // The two-step computation it replaces, for tests: cv::resize (INTER_LINEAR) of flow x 2^shift
  // to the working size, then model::flow_input.
  void apply_reference(const cv::Mat& forward, const cv::Mat& backward, std::span<float> out) const;

 private:
  // One output column's (or row's) weights over consecutive coarse columns (rows).
  struct Taps {
    int first = 0;
    std::vector<double> w;
  };
  static std::vector<Taps> taps(int coarse, int working, int model);

  cv::Size coarse_, working_, model_;
  int shift_;
  std::vector<Taps> cols_, rows_;
};

}  // namespace dvs::video
