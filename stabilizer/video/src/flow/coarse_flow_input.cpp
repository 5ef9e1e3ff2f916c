#include "dvs/video/coarse_flow_input.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "dvs/core/model/stab_model.hpp"

namespace dvs::video {

std::vector<CoarseFlowInput::Taps> CoarseFlowInput::taps(int coarse, int working, int model) {
  // cv::resize's INTER_LINEAR rule for output pixel d: f = (d + 0.5) * coarse / working - 0.5 in
  // float, taps floor(f) and floor(f) + 1 weighted 1 - frac and frac; left of the first sample
  // or right of the last, the edge sample alone.
  const double scale = static_cast<double>(coarse) / working;
  std::vector<Taps> out(static_cast<std::size_t>(model));
  for (int m = 0; m < model; ++m) {
    const int d0 = m * working / model, d1 = (m + 1) * working / model;
    std::vector<double> w(static_cast<std::size_t>(coarse), 0.0);
    for (int d = d0; d < d1; ++d) {
      float f = static_cast<float>((d + 0.5) * scale - 0.5);
      int s = static_cast<int>(std::floor(f));
      f -= static_cast<float>(s);
      if (s < 0) {
        s = 0;
        f = 0.0f;
      }
      if (s >= coarse - 1) {
        s = coarse - 1;
        f = 0.0f;
      }
      w[static_cast<std::size_t>(s)] += 1.0f - f;
      if (f != 0.0f) {
        w[static_cast<std::size_t>(s + 1)] += f;
      }
    }
    int first = 0, last = coarse - 1;
    while (w[static_cast<std::size_t>(first)] == 0.0)
      ++first;
    while (w[static_cast<std::size_t>(last)] == 0.0)
      --last;
    Taps& t = out[static_cast<std::size_t>(m)];
    t.first = first;
    for (int i = first; i <= last; ++i) {
      t.w.push_back(w[static_cast<std::size_t>(i)] / (d1 - d0));
    }
  }
  return out;
}

CoarseFlowInput::CoarseFlowInput(cv::Size coarse, cv::Size working, cv::Size model, int shift)
    : coarse_(coarse), working_(working), model_(model), shift_(shift) {
  if (coarse.width < 1 || coarse.height < 1 || model.width < 1 || model.height < 1 ||
      working.width < model.width || working.height < model.height || shift < 0 || shift > 8) {
    throw std::invalid_argument(
        "coarse flow input: sizes " + std::to_string(coarse.width) + "x" +
        std::to_string(coarse.height) + " -> " + std::to_string(working.width) + "x" +
        std::to_string(working.height) + " -> " + std::to_string(model.width) + "x" +
        std::to_string(model.height) + " (shift " + std::to_string(shift) + ") do not chain");
  }
  cols_ = taps(coarse.width, working.width, model.width);
  rows_ = taps(coarse.height, working.height, model.height);
}

void CoarseFlowInput::apply(const cv::Mat& forward, const cv::Mat& backward,
                            std::span<float> out) const {
  const std::size_t plane = static_cast<std::size_t>(model_.area());
  if (out.size() != 4 * plane) {
    throw std::invalid_argument("coarse flow input: the output holds " +
                                std::to_string(out.size()) + " floats, expected " +
                                std::to_string(4 * plane));
  }
  const double gain = static_cast<double>(1 << shift_);
  const double to_u = gain / working_.width, to_v = gain / working_.height;
  // Per coarse row: each output column's weighted sums of u and v.
  std::vector<double> rows(static_cast<std::size_t>(coarse_.height * model_.width) * 2);
  const cv::Mat* flows[2] = {&forward, &backward};
  for (int f = 0; f < 2; ++f) {
    const cv::Mat& flow = *flows[f];
    if (flow.type() != CV_32FC2 || flow.size() != coarse_) {
      throw std::invalid_argument("coarse flow input: expected a CV_32FC2 " +
                                  std::to_string(coarse_.width) + "x" +
                                  std::to_string(coarse_.height) + " flow");
    }
    for (int j = 0; j < coarse_.height; ++j) {
      const float* p = flow.ptr<float>(j);
      double* r = &rows[static_cast<std::size_t>(j * model_.width) * 2];
      for (int m = 0; m < model_.width; ++m) {
        const Taps& t = cols_[static_cast<std::size_t>(m)];
        double su = 0.0, sv = 0.0;
        for (std::size_t k = 0; k < t.w.size(); ++k) {
          const std::size_t i = 2 * (static_cast<std::size_t>(t.first) + k);
          su += t.w[k] * core::model::finite_flow_or_zero(p[i]);
          sv += t.w[k] * core::model::finite_flow_or_zero(p[i + 1]);
        }
        r[2 * m] = su;
        r[2 * m + 1] = sv;
      }
    }
    float* ou = &out[(2 * f) * plane];
    float* ov = &out[(2 * f + 1) * plane];
    for (int y = 0; y < model_.height; ++y) {
      const Taps& t = rows_[static_cast<std::size_t>(y)];
      for (int m = 0; m < model_.width; ++m) {
        double su = 0.0, sv = 0.0;
        for (std::size_t k = 0; k < t.w.size(); ++k) {
          const double* r =
              &rows[static_cast<std::size_t>((t.first + static_cast<int>(k)) * model_.width) * 2];
          su += t.w[k] * r[2 * m];
          sv += t.w[k] * r[2 * m + 1];
        }
        ou[static_cast<std::size_t>(y * model_.width + m)] = static_cast<float>(su * to_u);
        ov[static_cast<std::size_t>(y * model_.width + m)] = static_cast<float>(sv * to_v);
      }
    }
  }
}

void CoarseFlowInput::apply_reference(const cv::Mat& forward, const cv::Mat& backward,
                                      std::span<float> out) const {
  cv::Mat fw, bw;
  const double gain = static_cast<double>(1 << shift_);
  cv::resize(forward * gain, fw, working_, 0, 0, cv::INTER_LINEAR);
  cv::resize(backward * gain, bw, working_, 0, 0, cv::INTER_LINEAR);
  const std::size_t n = fw.total() * 2;
  core::model::flow_input({fw.ptr<float>(), n}, {bw.ptr<float>(), n}, working_.width,
                          working_.height, model_.width, model_.height, out);
}

}  // namespace dvs::video
