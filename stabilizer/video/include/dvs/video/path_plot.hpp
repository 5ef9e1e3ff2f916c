#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::video {

struct PlotSeries {
  std::string name;
  cv::Scalar color;  // BGR
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> values;  // one point per time, per axis
};

// A path as a series of rotation vectors in degrees relative to `reference` (log(q ⊗ ref*)), with
// times in seconds from `t0_ns`.
PlotSeries path_series(const core::smoothing::PosePath& path, const core::Quat& reference,
                       core::TimeNs t0_ns, const std::string& name, cv::Scalar color);

// Three stacked panels (x, y, z) of line plots with axes, ticks, labels and a legend, drawn with
// OpenCV. A series with an empty name is left out of the legend. Throws std::invalid_argument
// when no series has a point.
cv::Mat plot_series(const std::vector<PlotSeries>& series, const std::string& title,
                    const std::string& y_label, cv::Size size = {1200, 900});

// Writes a plot as PNG under the output rules (core::write_file_safely: a temporary beside the
// target, renamed when complete; never onto a device, FIFO or socket).
void write_plot_png(const std::filesystem::path& target, const cv::Mat& bgr,
                    core::Overwrite policy);

}  // namespace dvs::video
