#include "curve_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "dvs/video/path_plot.hpp"

namespace dvs::bench_rm {
namespace {

double nice_step(double span) {
  const double raw = span / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * p) {
      return m * p;
    }
  }
  return 10.0 * p;
}

std::string label(double v, double step) {
  char buf[32];
  const int d = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", d, v);
  return buf;
}

}  // namespace

void write_curve_plot(const std::string& path, const std::string& title, const std::string& x_label,
                      const std::string& y_label, const std::vector<Curve>& curves) {
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y1 = 0.0;
  for (const Curve& c : curves) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      x0 = std::min(x0, c.x[i]);
      x1 = std::max(x1, c.x[i]);
      y1 = std::max(y1, c.y[i]);
    }
  }
  if (x1 < x0) {
    throw std::runtime_error(path + ": nothing to plot");
  }
  const double pad = std::max(0.01, 0.05 * (x1 - x0));
  x0 -= pad;
  x1 += pad;
  y1 = y1 > 0 ? 1.1 * y1 : 1.0;
  const int W = 1100, H = 700, left = 90, right = 300, top = 50, bottom = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(left + (x - x0) / (x1 - x0) * (W - left - right)),
                     static_cast<int>(H - bottom - y / y1 * (H - top - bottom)));
  };
  const double xs = nice_step(x1 - x0), ys = nice_step(y1);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1; x += xs) {
    cv::line(img, px(x, 0), px(x, y1), cv::Scalar(225, 225, 225));
    cv::putText(img, label(x, xs), px(x, 0) + cv::Point(-14, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  for (double y = 0; y <= y1; y += ys) {
    cv::line(img, px(x0, y), px(x1, y), cv::Scalar(225, 225, 225));
    cv::putText(img, label(y, ys), px(x0, y) + cv::Point(-50, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  cv::rectangle(img, px(x0, y1), px(x1, 0), cv::Scalar(0, 0, 0));
  cv::putText(img, title, cv::Point(left + 120, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(0, 0, 0));
  cv::putText(img, x_label, cv::Point(left + 200, H - 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0));
  cv::putText(img, y_label, cv::Point(5, top - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0));
  int legend_y = top + 10;
  for (const Curve& c : curves) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      if (i > 0) {
        cv::line(img, px(c.x[i - 1], c.y[i - 1]), px(c.x[i], c.y[i]), c.color, 2, cv::LINE_AA);
      }
      cv::circle(img, px(c.x[i], c.y[i]), 4, c.color, cv::FILLED, cv::LINE_AA);
    }
    cv::line(img, cv::Point(W - right + 15, legend_y), cv::Point(W - right + 45, legend_y), c.color,
             3);
    cv::putText(img, c.name, cv::Point(W - right + 52, legend_y + 5), cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0));
    legend_y += 22;
  }
  // The sweep scripts rewrite their own plots on every run.
  video::write_plot_png(path, img, core::Overwrite::kYes);
}

}  // namespace dvs::bench_rm
