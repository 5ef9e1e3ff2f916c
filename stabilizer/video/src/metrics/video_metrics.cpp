#include "dvs/video/video_metrics.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "dvs/video/video_io.hpp"

namespace dvs::video {

SequenceEvaluator::SequenceEvaluator(EvalOptions options)
    : options_(options), matcher_(options.matcher) {
  if (options.work_width < 64) {
    throw std::invalid_argument("evaluation width must be at least 64 pixels");
  }
}

cv::Mat SequenceEvaluator::to_work_gray(const cv::Mat& frame) const {
  cv::Mat gray;
  if (frame.channels() == 3) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = frame;
  }
  if (gray.cols != options_.work_width) {
    const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(gray.rows) *
                                                           options_.work_width / gray.cols)));
    cv::Mat small;
    cv::resize(gray, small, {options_.work_width, h}, 0, 0, cv::INTER_AREA);
    return small;
  }
  return gray.clone();
}

void SequenceEvaluator::add(const cv::Mat& input_frame, const cv::Mat& output_frame) {
  const cv::Mat in = to_work_gray(input_frame);
  // The same frame as input and output (scoring an unstabilized clip) is detected once.
  const bool same = input_frame.data == output_frame.data && input_frame.size == output_frame.size;
  const cv::Mat out = same ? in : to_work_gray(output_frame);
  const Features fin = matcher_.detect(in);
  Features fout = same ? fin : matcher_.detect(out);
  FrameEval e;
  if (const auto fit = matcher_.fit(fin, fout)) {
    e.matched = true;
    e.inliers = fit->inliers;
    e.in_to_out = fit->h;
    e.distortion = homography_distortion(fit->h);
    e.scale = homography_scale(fit->h);
    e.correlation = patch_correlation(in, out, fit->h, options_.correlation_patch);
  }
  if (have_prev_) {
    auto& prev = result_.per_frame.back();
    if (const auto pair = matcher_.fit(prev_out_, fout)) {
      prev.pair_matched = true;
      prev.to_next = pair->h;
    }
  }
  result_.per_frame.push_back(e);
  prev_out_ = std::move(fout);
  have_prev_ = true;
}

EvalResult SequenceEvaluator::finish() {
  EvalResult r = result_;
  r.frames = static_cast<long>(r.per_frame.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double dsum = 0.0, dmin = 1.0, fsum = 0.0, csum = 0.0;
  long matched = 0, corr_n = 0;
  for (std::size_t k = 0; k < r.per_frame.size(); ++k) {
    const auto& e = r.per_frame[k];
    if (!e.matched) {
      ++r.frames_failed;
    } else {
      ++matched;
      dsum += e.distortion;
      dmin = std::min(dmin, e.distortion);
      fsum += 1.0 / e.scale;
      if (std::isfinite(e.correlation)) {
        csum += e.correlation;
        ++corr_n;
      }
    }
    if (k + 1 < r.per_frame.size() && !e.pair_matched) {
      ++r.pairs_failed;
    }
  }
  r.distortion_mean = matched ? dsum / matched : nan;
  r.distortion_min = matched ? dmin : nan;
  r.fov_ratio = matched ? fsum / matched : nan;
  r.correlation = corr_n ? csum / corr_n : nan;
  // Stability over runs of matched consecutive pairs.
  double wsum = 0.0;
  StabilityScore acc;
  std::vector<cv::Matx33d> run;
  auto flush = [&]() {
    if (static_cast<int>(run.size()) + 1 >= options_.min_stability_run) {
      const StabilityScore s = stability_from_pairs(run);
      if (std::isfinite(s.combined)) {
        const double w = static_cast<double>(run.size());
        acc.translation += w * s.translation;
        acc.rotation += w * s.rotation;
        acc.combined += w * s.combined;
        wsum += w;
      }
    }
    run.clear();
  };
  for (std::size_t k = 0; k + 1 < r.per_frame.size(); ++k) {
    if (r.per_frame[k].pair_matched) {
      run.push_back(r.per_frame[k].to_next);
    } else {
      flush();
    }
  }
  flush();
  if (wsum > 0.0) {
    r.stability = {acc.translation / wsum, acc.rotation / wsum, acc.combined / wsum};
  } else {
    r.stability = {nan, nan, nan};
  }
  return r;
}

EvalResult evaluate_videos(const std::filesystem::path& input, const std::filesystem::path& output,
                           const EvalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  VideoReader in(input);
  VideoReader out(output);
  SequenceEvaluator eval(options);
  cv::Mat a, b;
  while ((options.max_frames <= 0 || in.next_index() < options.max_frames) && in.read(a) &&
         out.read(b)) {
    eval.add(a, b);
  }
  if (in.next_index() == 0) {
    throw VideoError(input.string() + ": no frame could be decoded");
  }
  EvalResult r = eval.finish();
  if (r.frames == 0) {
    throw VideoError(output.string() + ": no frame could be decoded");
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.output_width = out.info().width;
  r.output_height = out.info().height;
  return r;
}

}  // namespace dvs::video
