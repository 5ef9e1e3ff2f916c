#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

// An x-y line chart with markers and a legend, for jitter-against-kept-FOV curves.
namespace dvs::bench_rm {

struct Curve {
  std::string name;
  cv::Scalar color;
  std::vector<double> x, y;
};

// Writes a PNG (throws std::runtime_error naming the file when it cannot).
void write_curve_plot(const std::string& path, const std::string& title, const std::string& x_label,
                      const std::string& y_label, const std::vector<Curve>& curves);

}  // namespace dvs::bench_rm
