#include "dvs/video/path_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "image_codec.hpp"

namespace dvs::video {

PlotSeries path_series(const core::smoothing::PosePath& path, const core::Quat& reference,
                       core::TimeNs t0_ns, const std::string& name, cv::Scalar color) {
  PlotSeries s{name, color, {}, {}};
  const core::Quat ref_inv = core::conjugate(reference);
  for (std::size_t k = 0; k < path.size(); ++k) {
    s.t_s.push_back(static_cast<double>(path.t_ns[k] - t0_ns) * 1e-9);
    s.values.push_back(core::smoothing::rotation_log(path.q[k] * ref_inv) * (180.0 / M_PI));
  }
  return s;
}

namespace {
// A "nice" tick spacing (1, 2 or 5 times a power of ten) giving about `target` ticks over span.
double tick_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * p) {
      return m * p;
    }
  }
  return 10.0 * p;
}

std::string format_tick(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}
}  // namespace

cv::Mat plot_series(const std::vector<PlotSeries>& series, const std::string& title,
                    const std::string& y_label, cv::Size size) {
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
  bool any = false;
  for (const auto& s : series) {
    for (double t : s.t_s) {
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
      any = true;
    }
  }
  if (!any) {
    throw std::invalid_argument("plot: no series has a point");
  }
  if (t_max <= t_min) {
    t_max = t_min + 1.0;
  }
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
  cv::putText(img, title, {20, 30}, font, 0.8, ink, 2, cv::LINE_AA);
  const int left = 90, right = 30, top = 50, bottom = 60, gap = 40;
  const int panel_h = (size.height - top - bottom - 2 * gap) / 3;
  const char* axes[3] = {"x (tilt)", "y (pan)", "z (roll)"};
  for (int a = 0; a < 3; ++a) {
    const cv::Rect box(left, top + a * (panel_h + gap), size.width - left - right, panel_h);
    double v_min = std::numeric_limits<double>::infinity(), v_max = -v_min;
    for (const auto& s : series) {
      for (const auto& v : s.values) {
        v_min = std::min(v_min, v[a]);
        v_max = std::max(v_max, v[a]);
      }
    }
    if (!(v_max - v_min > 1e-9)) {
      v_min -= 0.5;
      v_max += 0.5;
    }
    const double pad = 0.05 * (v_max - v_min);
    v_min -= pad;
    v_max += pad;
    auto to_px = [&](double t, double v) {
      return cv::Point2d(box.x + (t - t_min) / (t_max - t_min) * box.width,
                         box.y + box.height - (v - v_min) / (v_max - v_min) * box.height);
    };
    const double ys = tick_step(v_max - v_min, 5);
    for (double v = std::ceil(v_min / ys) * ys; v <= v_max; v += ys) {
      const cv::Point2d p = to_px(t_min, v);
      cv::line(img, {box.x, static_cast<int>(p.y)}, {box.x + box.width, static_cast<int>(p.y)},
               grid, 1);
      cv::putText(img, format_tick(v, ys), {box.x - 70, static_cast<int>(p.y) + 5}, font, 0.45, ink,
                  1, cv::LINE_AA);
    }
    const double xs = tick_step(t_max - t_min, 10);
    for (double t = std::ceil(t_min / xs) * xs; t <= t_max + 1e-9; t += xs) {
      const cv::Point2d p = to_px(t, v_min);
      cv::line(img, {static_cast<int>(p.x), box.y}, {static_cast<int>(p.x), box.y + box.height},
               grid, 1);
      cv::putText(img, format_tick(t, xs), {static_cast<int>(p.x) - 10, box.y + box.height + 18},
                  font, 0.45, ink, 1, cv::LINE_AA);
    }
    cv::rectangle(img, box, ink, 1);
    cv::putText(img, std::string(axes[a]) + ", " + y_label, {box.x + 8, box.y + 18}, font, 0.5, ink,
                1, cv::LINE_AA);
    std::vector<cv::Point> pts;
    for (const auto& s : series) {
      pts.clear();
      for (std::size_t k = 0; k < s.values.size(); ++k) {
        pts.push_back(to_px(s.t_s[k], s.values[k][a]));
      }
      if (pts.size() >= 2) {
        cv::polylines(img, pts, false, s.color, 2, cv::LINE_AA);
      }
    }
  }
  cv::putText(img, "time (s)", {size.width / 2 - 40, size.height - 15}, font, 0.55, ink, 1,
              cv::LINE_AA);
  // Legend on the title line, left to right after the title.
  int lx = std::max(size.width / 2, 20 + 14 * static_cast<int>(title.size()));
  for (const auto& s : series) {
    if (s.name.empty()) {
      continue;  // a further piece of a series already named (one curve drawn in parts)
    }
    cv::line(img, {lx, 25}, {lx + 30, 25}, s.color, 3, cv::LINE_AA);
    cv::putText(img, s.name, {lx + 38, 30}, font, 0.5, ink, 1, cv::LINE_AA);
    lx += 60 + 10 * static_cast<int>(s.name.size());
  }
  return img;
}

void write_plot_png(const std::filesystem::path& target, const cv::Mat& bgr,
                    core::Overwrite policy) {
  core::write_file_safely(target, write_png_bytes(bgr), policy);
}

}  // namespace dvs::video
