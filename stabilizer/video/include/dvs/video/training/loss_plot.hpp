#pragma once

#include <string>
#include <vector>

// A PNG of the training curves (OpenCV drawing): one panel, log-scale y, one colour per series.
namespace dvs::video::training {

struct Series {
  std::string name;
  std::vector<double> x, y;  // points with y <= 0 are skipped (log scale)
};

// A vertical line at update `x` labelled `label` (the start of a training stage).
struct Marker {
  double x = 0.0;
  std::string label;
};

void write_loss_plot(const std::string& path, const std::vector<Series>& series,
                     const std::string& title, const std::vector<Marker>& markers = {});

}  // namespace dvs::video::training
