#include "dvs/video/training/loss_plot.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dvs/core/io/output_file.hpp"

namespace dvs::video::training {

void write_loss_plot(const std::string& path, const std::vector<Series>& series,
                     const std::string& title, const std::vector<Marker>& markers,
                     core::Overwrite policy) {
  const int W = 1000, H = 600, L = 80, R = 170, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (s.y[i] > 0 && std::isfinite(s.y[i])) {
        x0 = std::min(x0, s.x[i]);
        x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, std::log10(s.y[i]));
        y1 = std::max(y1, std::log10(s.y[i]));
      }
    }
  }
  if (x0 > x1) {
    x0 = 0;
    x1 = 1;
    y0 = -1;
    y1 = 0;
  }
  y0 = std::floor(y0);
  y1 = std::max(std::ceil(y1), y0 + 1);
  if (x1 <= x0) {
    x1 = x0 + 1;
  }
  auto px = [&](double x) { return L + static_cast<int>((x - x0) / (x1 - x0) * (W - L - R)); };
  auto py = [&](double ly) { return T + static_cast<int>((y1 - ly) / (y1 - y0) * (H - T - B)); };
  cv::rectangle(img, {L, T}, {W - R, H - B}, cv::Scalar(0, 0, 0));
  for (int d = static_cast<int>(y0); d <= static_cast<int>(y1); ++d) {
    cv::line(img, {L, py(d)}, {W - R, py(d)}, cv::Scalar(220, 220, 220));
    cv::putText(img, "1e" + std::to_string(d), {5, py(d) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  cv::putText(img, title, {L, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0));
  // Round tick steps (1, 2 or 5 × 10^n) so that about five labels fit under the axis.
  const double raw = (x1 - x0) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(std::max(raw, 1.0))));
  const double step = raw <= mag       ? mag
                      : raw <= 2 * mag ? 2 * mag
                      : raw <= 5 * mag ? 5 * mag
                                       : 10 * mag;
  for (double t = std::ceil(x0 / step) * step; t <= x1; t += step) {
    cv::line(img, {px(t), H - B}, {px(t), H - B + 5}, cv::Scalar(0, 0, 0));
    cv::putText(img, std::to_string(static_cast<long>(t)), {px(t) - 15, H - B + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  cv::putText(img, "update", {W - R - 60, H - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0));
  for (const Marker& m : markers) {
    if (m.x > x0 && m.x < x1) {
      for (int y = T; y < H - B; y += 8) {  // dashed, so it reads as a boundary, not a curve
        cv::line(img, {px(m.x), y}, {px(m.x), std::min(y + 4, H - B)}, cv::Scalar(120, 120, 120));
      }
      cv::putText(img, m.label, {px(m.x) + 4, T + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(90, 90, 90));
    }
  }
  const cv::Scalar colours[] = {{200, 0, 0},   {0, 150, 0},   {0, 0, 220}, {200, 0, 200},
                                {0, 150, 200}, {100, 100, 0}, {0, 0, 0},   {0, 120, 255}};
  for (std::size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar c = colours[k % std::size(colours)];
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < series[k].x.size(); ++i) {
      if (series[k].y[i] > 0 && std::isfinite(series[k].y[i])) {
        pts.emplace_back(px(series[k].x[i]), py(std::log10(series[k].y[i])));
      }
    }
    if (pts.size() > 1) {
      cv::polylines(img, pts, false, c, 1, cv::LINE_AA);
    }
    cv::putText(img, series[k].name, {W - R + 10, T + 20 + 22 * static_cast<int>(k)},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) {
    throw std::runtime_error("cannot encode the loss plot " + path);
  }
  core::write_file_safely(path, std::string(png.begin(), png.end()), policy);
}

LossCurves::LossCurves(const std::array<int, 3>& stages) : series_(core::losses::kLossTerms + 1) {
  series_[0].name = "total";
  for (int t = 0; t < core::losses::kLossTerms; ++t) {
    series_[static_cast<std::size_t>(t) + 1].name = core::losses::loss_name(t);
  }
  if (stages[1] > 0) {
    markers_.push_back({stages[0] + 0.5, "stage 2"});
  }
  if (stages[2] > 0) {
    markers_.push_back({stages[0] + stages[1] + 0.5, "stage 3"});
  }
}

void LossCurves::add(std::uint64_t update, const core::training::UpdateStats& stats) {
  const double x = static_cast<double>(update);
  series_[0].x.push_back(x);
  series_[0].y.push_back(stats.total);
  for (int t = 0; t < core::losses::kLossTerms; ++t) {
    series_[static_cast<std::size_t>(t) + 1].x.push_back(x);
    series_[static_cast<std::size_t>(t) + 1].y.push_back(stats.terms[static_cast<std::size_t>(t)]);
  }
}

void LossCurves::write(const std::string& path, const std::string& title) const {
  write_loss_plot(path, series_, title, markers_);
}

}  // namespace dvs::video::training
