#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

namespace dvs::tools {

namespace {
// A finite value rounded to 6 significant digits (as the table prints them), null otherwise.
nlohmann::ordered_json num(double v) {
  if (!std::isfinite(v))
    return nullptr;
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return std::strtod(b, nullptr);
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
  using json = nlohmann::ordered_json;  // the keys in the order written
  const auto& m = r.metrics;
  json o;
  o["label"] = r.label;
  o["input"] = r.input;
  o["output"] = r.output;
  o["frames"] = m.frames;
  o["frames_failed"] = m.frames_failed;
  o["pairs_failed"] = m.pairs_failed;
  o["stability"] = num(m.stability.combined);
  o["stability_translation"] = num(m.stability.translation);
  o["stability_rotation"] = num(m.stability.rotation);
  o["distortion"] = num(m.distortion_min);
  o["distortion_mean"] = num(m.distortion_mean);
  o["fov_ratio"] = num(m.fov_ratio);
  o["correlation"] = num(m.correlation);
  o["seconds"] = num(m.seconds);
  if (r.residual) {
    o["residual_hf_rms_deg"] = num(r.residual->hf_rms_deg);
    o["residual_hf_rms_px"] = num(r.residual->hf_rms_px);
    o["residual_hf_max_deg"] = num(r.residual->hf_max_deg);
    o["residual_rms_deg"] = num(r.residual->rms_deg);
  }
  if (r.path_stability) {
    o["path_stability"] = num(r.path_stability->combined);
    o["path_stability_translation"] = num(r.path_stability->translation);
    o["path_stability_rotation"] = num(r.path_stability->rotation);
  }
  if (r.image_motion_input && r.image_motion_output) {
    o["image_motion_hf_px_input"] = num(r.image_motion_input->hf_rms_px);
    o["image_motion_hf_px_output"] = num(r.image_motion_output->hf_rms_px);
    o["image_motion_median_px_input"] = num(r.image_motion_input->median_px);
    o["image_motion_median_px_output"] = num(r.image_motion_output->median_px);
  }
  json frames = json::array();
  for (const auto& f : m.per_frame) {
    json e;
    e["matched"] = f.matched;
    e["inliers"] = f.inliers;
    e["distortion"] = f.matched ? num(f.distortion) : json();
    e["scale"] = f.matched ? num(f.scale) : json();
    e["correlation"] = f.matched ? num(f.correlation) : json();
    e["pair_matched"] = f.pair_matched;
    if (f.pair_matched) {  // the homography the stability chains, so a reader can redo it
      json h = json::array();
      for (int i = 0; i < 9; ++i) {
        h.push_back(num(f.to_next(i / 3, i % 3)));
      }
      e["to_next"] = std::move(h);
    }
    frames.push_back(std::move(e));
  }
  o["per_frame"] = std::move(frames);
  return o.dump(2) + "\n";
}

}  // namespace dvs::tools
