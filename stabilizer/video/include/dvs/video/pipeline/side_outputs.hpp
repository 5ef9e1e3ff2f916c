#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "dvs/core/io/output_file.hpp"
#include "dvs/video/i420_planes.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/video_io.hpp"

// dvs_run's side outputs: the side-by-side video, fed by the encoder, and the camera path's CSV
// and plot, made from the run's paths at the end. Each does nothing when its path is empty.
namespace dvs::video::pipeline {

// Input | output at half size each, in the main output's encoding.
class SideBySideOutput {
 public:
  // Throws VideoError when the frame is too small to halve. `widen_input`: an 8-bit input whose
  // output is 10-bit.
  SideBySideOutput(const std::filesystem::path& path, cv::Size frame, double fps,
                   const EncodeOptions& encode, bool widen_input);
  bool enabled() const { return writer_.has_value(); }
  // `out`: the rendered kI420 frame of the input `in`.
  void write(const I420Planes& in, const cv::Mat& out, std::int64_t pts_ns);
  void close();

 private:
  cv::Size frame_;
  int half_w_;
  int half_h_;
  bool widen_input_;
  std::optional<VideoWriter> writer_;
  cv::Mat both_;
};

// The --path-csv and --plot files: created (as temporaries) when the run starts, written
// complete once the paths are known, renamed with the videos.
class PathOutputs {
 public:
  PathOutputs(const std::filesystem::path& csv, const std::filesystem::path& plot_png,
              core::Overwrite policy);
  // Writes both files' contents into their temporaries.
  void write(const RunResult& result, long first_frame);
  void commit();

 private:
  std::filesystem::path plot_path_;
  std::optional<core::OutputFile> csv_;
  std::optional<core::OutputFile> plot_;
};

}  // namespace dvs::video::pipeline
