#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace dvs::tools {

namespace {
std::string num(double v) {
  if (!std::isfinite(v))
    return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\')
      o += '\\';
    o += c;
  }
  return o;
}
}  // namespace

std::string format_table(const Report& r) {
  const auto& m = r.metrics;
  char b[2048];
  std::snprintf(b, sizeof b,
                "%s\n"
                "  frames                 %ld (input->output failed: %ld, output pairs failed: "
                "%ld)\n"
                "  stability              %.4f (translation %.4f, rotation %.4f)\n"
                "  distortion             %.4f worst, %.4f mean (1 = none)\n"
                "  FOV ratio              %.4f\n"
                "  correlation            %.4f\n"
                "  evaluation time        %.2f s\n",
                r.label.c_str(), m.frames, m.frames_failed, m.pairs_failed, m.stability.combined,
                m.stability.translation, m.stability.rotation, m.distortion_min, m.distortion_mean,
                m.fov_ratio, m.correlation, m.seconds);
  std::string s = b;
  if (r.residual) {
    std::snprintf(b, sizeof b,
                  "  residual vs truth      %.4f deg rms high-frequency (%.2f px), %.4f deg max; "
                  "%.4f deg rms overall\n",
                  r.residual->hf_rms_deg, r.residual->hf_rms_px, r.residual->hf_max_deg,
                  r.residual->rms_deg);
    s += b;
  }
  if (r.path_stability) {
    std::snprintf(b, sizeof b,
                  "  path stability         %.4f (translation %.4f, rotation %.4f): the same score "
                  "on the path's ideal views, without matching error\n",
                  r.path_stability->combined, r.path_stability->translation,
                  r.path_stability->rotation);
    s += b;
  }
  if (r.image_motion_input && r.image_motion_output) {
    std::snprintf(b, sizeof b,
                  "  image motion (HF rms)  input %.3f px, output %.3f px (median per pair %.3f / "
                  "%.3f px; %ld / %ld pairs unmeasured)\n",
                  r.image_motion_input->hf_rms_px, r.image_motion_output->hf_rms_px,
                  r.image_motion_input->median_px, r.image_motion_output->median_px,
                  r.image_motion_input->failed_pairs, r.image_motion_output->failed_pairs);
    s += b;
  }
  return s;
}

std::string format_json(const Report& r) {
  const auto& m = r.metrics;
  std::ostringstream o;
  o << "{\n  \"label\": \"" << esc(r.label) << "\",\n  \"input\": \"" << esc(r.input)
    << "\",\n  \"output\": \"" << esc(r.output) << "\",\n  \"frames\": " << m.frames
    << ",\n  \"frames_failed\": " << m.frames_failed << ",\n  \"pairs_failed\": " << m.pairs_failed
    << ",\n  \"stability\": " << num(m.stability.combined)
    << ",\n  \"stability_translation\": " << num(m.stability.translation)
    << ",\n  \"stability_rotation\": " << num(m.stability.rotation)
    << ",\n  \"distortion\": " << num(m.distortion_min)
    << ",\n  \"distortion_mean\": " << num(m.distortion_mean)
    << ",\n  \"fov_ratio\": " << num(m.fov_ratio) << ",\n  \"correlation\": " << num(m.correlation)
    << ",\n  \"seconds\": " << num(m.seconds);
  if (r.residual) {
    o << ",\n  \"residual_hf_rms_deg\": " << num(r.residual->hf_rms_deg)
      << ",\n  \"residual_hf_rms_px\": " << num(r.residual->hf_rms_px)
      << ",\n  \"residual_hf_max_deg\": " << num(r.residual->hf_max_deg)
      << ",\n  \"residual_rms_deg\": " << num(r.residual->rms_deg);
  }
  if (r.path_stability) {
    o << ",\n  \"path_stability\": " << num(r.path_stability->combined)
      << ",\n  \"path_stability_translation\": " << num(r.path_stability->translation)
      << ",\n  \"path_stability_rotation\": " << num(r.path_stability->rotation);
  }
  if (r.image_motion_input && r.image_motion_output) {
    o << ",\n  \"image_motion_hf_px_input\": " << num(r.image_motion_input->hf_rms_px)
      << ",\n  \"image_motion_hf_px_output\": " << num(r.image_motion_output->hf_rms_px)
      << ",\n  \"image_motion_median_px_input\": " << num(r.image_motion_input->median_px)
      << ",\n  \"image_motion_median_px_output\": " << num(r.image_motion_output->median_px);
  }
  o << ",\n  \"per_frame\": [";
  for (std::size_t k = 0; k < m.per_frame.size(); ++k) {
    const auto& f = m.per_frame[k];
    o << (k ? ",\n    " : "\n    ") << "{\"matched\": " << (f.matched ? "true" : "false")
      << ", \"inliers\": " << f.inliers
      << ", \"distortion\": " << (f.matched ? num(f.distortion) : "null")
      << ", \"scale\": " << (f.matched ? num(f.scale) : "null")
      << ", \"correlation\": " << (f.matched ? num(f.correlation) : "null")
      << ", \"pair_matched\": " << (f.pair_matched ? "true" : "false");
    if (f.pair_matched) {  // the homography the stability chains, so a reader can redo it
      o << ", \"to_next\": [";
      for (int i = 0; i < 9; ++i) {
        o << (i ? ", " : "") << num(f.to_next(i / 3, i % 3));
      }
      o << "]";
    }
    o << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

}  // namespace dvs::tools
