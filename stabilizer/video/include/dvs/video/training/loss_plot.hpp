#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/training/trainer.hpp"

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

// Written under a temporary name and renamed (core::OutputFile), as `policy` allows.
void write_loss_plot(const std::string& path, const std::vector<Series>& series,
                     const std::string& title, const std::vector<Marker>& markers = {},
                     core::Overwrite policy = core::Overwrite::kYes);

// A training run's curves: the total and each loss term per update, the stage starts marked.
class LossCurves {
 public:
  explicit LossCurves(const std::array<int, 3>& stages);
  void add(std::uint64_t update, const core::training::UpdateStats& stats);  // update: 1-based
  void write(const std::string& path, const std::string& title) const;

 private:
  std::vector<Series> series_;
  std::vector<Marker> markers_;
};

}  // namespace dvs::video::training
