#include <string>
#include <vector>

#include "../image_codec.hpp"
#include "dvs/core/smoothing/camera_path_csv.hpp"
#include "dvs/video/path_plot.hpp"
#include "dvs/video/pipeline/side_outputs.hpp"

namespace dvs::video::pipeline {

namespace {
std::string plot_bytes(const std::filesystem::path& path, const core::smoothing::PosePath& real,
                       const core::smoothing::PosePath& virt) {
  if (real.empty()) {
    throw VideoError(path.string() + ": no frames to plot");
  }
  const core::Quat ref = real.q.front();
  const core::TimeNs t0 = real.t_ns.front();
  std::vector<PlotSeries> series{path_series(real, ref, t0, "real", cv::Scalar(60, 60, 220)),
                                 path_series(virt, ref, t0, "virtual", cv::Scalar(200, 120, 0))};
  const cv::Mat img = plot_series(series, "camera rotation, real vs virtual", "degrees");
  return write_png_bytes(img);
}
}  // namespace

PathOutputs::PathOutputs(const std::filesystem::path& csv, const std::filesystem::path& plot_png,
                         core::Overwrite policy)
    : plot_path_(plot_png) {
  if (!csv.empty()) {
    csv_.emplace(csv, policy);
  }
  if (!plot_png.empty()) {
    plot_.emplace(plot_png, policy);
  }
}

void PathOutputs::write(const RunResult& result, long first_frame) {
  if (csv_) {
    const std::string text =
        core::smoothing::format_camera_path_csv(result.real_path, result.virtual_path, first_frame);
    csv_->write_all(text.data(), text.size());
  }
  if (plot_) {
    const std::string png = plot_bytes(plot_path_, result.real_path, result.virtual_path);
    plot_->write_all(png.data(), png.size());
  }
}

void PathOutputs::commit() {
  if (csv_)
    csv_->commit();
  if (plot_)
    plot_->commit();
}

}  // namespace dvs::video::pipeline
