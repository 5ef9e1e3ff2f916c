#include "dvs/core/lens/lens_profile.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dvs/core/lens/lens_plausibility.hpp"
#include "dvs/engine/io/bounded_read.hpp"

namespace dvs::core {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxProfileBytes = 4 << 20;
constexpr int kMaxDepth = 64;

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& what) {
  throw LensProfileError(source + ": field '" + field + "': " + what);
}

std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) {
    s = s.substr(0, 57) + "...";
  }
  return s;
}

// Deep nesting is refused before parsing: nothing in a profile nests beyond 4 levels.
void check_depth(std::string_view text, const std::string& source) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) {
        throw LensProfileError(source + ": JSON nested deeper than " + std::to_string(kMaxDepth) +
                               " levels; not a lens profile");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

std::string optional_string(const json& root, const char* key, const std::string& source) {
  const auto it = root.find(key);
  if (it == root.end() || it->is_null()) {
    return {};
  }
  if (!it->is_string()) {
    fail(source, key, "expected a string, got " + shown(*it));
  }
  return it->get<std::string>();
}

double number(const json& v, const std::string& field, const std::string& source) {
  if (!v.is_number()) {
    fail(source, field, "expected a number, got " + shown(v));
  }
  const double d = v.get<double>();
  if (!std::isfinite(d)) {
    fail(source, field, "expected a finite number, got " + shown(v));
  }
  return d;
}

void dimension(const json& root, const char* key, const std::string& source, bool required,
               std::optional<int>& w, std::optional<int>& h) {
  const auto it = root.find(key);
  if (it == root.end() || it->is_null()) {
    if (required) {
      fail(source, key, "missing; expected {\"w\": width, \"h\": height} in pixels");
    }
    return;
  }
  if (!it->is_object()) {
    fail(source, key, "expected {\"w\": width, \"h\": height}, got " + shown(*it));
  }
  for (const char* c : {"w", "h"}) {
    const std::string field = std::string(key) + "." + c;
    const auto v = it->find(c);
    if (v == it->end()) {
      fail(source, field, "missing");
    }
    if (!v->is_number_integer() && !v->is_number_unsigned()) {
      fail(source, field, "expected a whole number of pixels, got " + shown(*v));
    }
    const auto n = v->get<std::int64_t>();
    if (n < 1 || n > 100000) {
      fail(source, field, "expected 1..100000 pixels, got " + std::to_string(n));
    }
    (c[0] == 'w' ? w : h) = static_cast<int>(n);
  }
}

LensKind model_kind(const json& root, const std::string& source) {
  const auto it = root.find("distortion_model");
  if (it != root.end() && !it->is_null()) {
    if (!it->is_string()) {
      fail(source, "distortion_model", "expected a string, got " + shown(*it));
    }
    const std::string m = it->get<std::string>();
    if (m == "opencv_fisheye") {
      return LensKind::kFisheye;
    }
    if (m == "opencv_standard") {
      return LensKind::kRadialTangential;
    }
    fail(source, "distortion_model",
         "'" + m + "' is not supported (dvs reads opencv_fisheye and opencv_standard)");
  }
  const auto standard = root.find("use_opencv_standard");
  if (standard != root.end() && !standard->is_null()) {
    if (!standard->is_boolean()) {
      fail(source, "use_opencv_standard", "expected true or false, got " + shown(*standard));
    }
    if (standard->get<bool>()) {
      return LensKind::kRadialTangential;
    }
  }
  return LensKind::kFisheye;  // Gyroflow's default model
}

void read_params(const json& params, const std::string& key, LensKind kind,
                 const std::string& source, LensProfile& p) {
  if (!params.is_object()) {
    fail(source, key,
         "expected an object with camera_matrix and distortion_coeffs, got " + shown(params));
  }
  const auto m = params.find("camera_matrix");
  const std::string mf = key + ".camera_matrix";
  if (m == params.end()) {
    fail(source, mf, "missing; expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  if (!m->is_array() || m->size() != 3) {
    fail(source, mf, "expected 3 rows [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], got " + shown(*m));
  }
  for (int r = 0; r < 3; ++r) {
    const json& row = (*m)[static_cast<std::size_t>(r)];
    const std::string rf = mf + "[" + std::to_string(r) + "]";
    if (!row.is_array() || row.size() != 3) {
      fail(source, rf, "expected 3 numbers, got " + shown(row));
    }
    for (int c = 0; c < 3; ++c) {
      p.camera_matrix(r, c) =
          number(row[static_cast<std::size_t>(c)], rf + "[" + std::to_string(c) + "]", source);
    }
  }
  const Eigen::Matrix3d& k = p.camera_matrix;
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0)) {
    fail(source, mf,
         "fx and fy must be positive, got " + std::to_string(k(0, 0)) + " and " +
             std::to_string(k(1, 1)));
  }
  if (k(0, 0) > 1e7 || k(1, 1) > 1e7) {
    fail(source, mf, "focal lengths over 1e7 pixels are not a camera");
  }
  if (k(0, 1) != 0.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 || k(2, 1) != 0.0 || k(2, 2) != 1.0) {
    fail(source, mf, "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew)");
  }
  const auto d = params.find("distortion_coeffs");
  const std::string df = key + ".distortion_coeffs";
  if (d == params.end() || !d->is_array()) {
    fail(source, df, "missing or not an array of numbers");
  }
  p.distortion_coeffs.clear();
  for (std::size_t i = 0; i < d->size(); ++i) {
    p.distortion_coeffs.push_back(number((*d)[i], df + "[" + std::to_string(i) + "]", source));
  }
  const std::size_t n = p.distortion_coeffs.size();
  if (kind == LensKind::kFisheye && n != 4) {
    fail(source, df, "opencv_fisheye needs 4 coefficients k1..k4, got " + std::to_string(n));
  }
  if (kind == LensKind::kRadialTangential) {
    if (n == 4) {
      p.distortion_coeffs.push_back(0.0);
    } else if (n != 5) {
      fail(source, df,
           "opencv_standard needs k1, k2, p1, p2[, k3] (4 or 5), got " + std::to_string(n));
    }
  }
  const auto rms = params.find("RMS_error");
  if (rms != params.end() && !rms->is_null()) {
    p.rms_error = number(*rms, key + ".RMS_error", source);
  }
}

}  // namespace

LensModel LensProfile::lens() const {
  const Intrinsics k{camera_matrix(0, 0), camera_matrix(1, 1), camera_matrix(0, 2),
                     camera_matrix(1, 2), calib_width,         calib_height};
  try {
    if (kind == LensKind::kFisheye) {
      return LensModel::fisheye(k, {distortion_coeffs.at(0), distortion_coeffs.at(1),
                                    distortion_coeffs.at(2), distortion_coeffs.at(3)});
    }
    if (kind == LensKind::kRadialTangential) {
      return LensModel::radial_tangential(
          k, {distortion_coeffs.at(0), distortion_coeffs.at(1), distortion_coeffs.at(2),
              distortion_coeffs.at(3), distortion_coeffs.at(4)});
    }
    return LensModel::pinhole(k);
  } catch (const std::out_of_range&) {
    throw LensProfileError(source + ": too few distortion coefficients for " + to_string(kind));
  } catch (const std::invalid_argument& e) {
    throw LensProfileError(source + ": " + e.what());
  }
}

LensModel LensProfile::lens_for_frame(int w, int h) const {
  if (w <= 0 || h <= 0) {
    throw LensProfileError(source + ": cannot apply the lens to a " + std::to_string(w) + "x" +
                           std::to_string(h) + " frame");
  }
  const double a = static_cast<double>(w) / h;
  const double b = static_cast<double>(calib_width) / calib_height;
  if (std::abs(a / b - 1.0) > 0.005) {
    throw LensProfileError(source + ": calibrated at " + std::to_string(calib_width) + "x" +
                           std::to_string(calib_height) + " but the video is " + std::to_string(w) +
                           "x" + std::to_string(h) +
                           " (another aspect ratio: a crop or another sensor mode needs its own "
                           "profile)");
  }
  LensModel m = lens().scaled_to(w, h);
  try {
    check_lens_over_frame(m, source);
  } catch (const ImplausibleValue& e) {
    throw LensProfileError(e.what());
  }
  return m;
}

namespace {
LensProfile parse_document(std::string_view text, const std::string& source);
}  // namespace

LensProfile parse_lens_profile(std::string_view text, const std::string& source) {
  try {
    return parse_document(text, source);
  } catch (const json::exception& e) {
    // Anything the field checks above did not foresee still names the file.
    throw LensProfileError(source + ": " + e.what());
  }
}

namespace {
LensProfile parse_document(std::string_view text, const std::string& source) {
  if (text.size() > kMaxProfileBytes) {
    throw LensProfileError(source + ": " + std::to_string(text.size()) +
                           " bytes is too large for a lens profile");
  }
  check_depth(text, source);
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw LensProfileError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!root.is_object()) {
    throw LensProfileError(source + ": expected a JSON object (a Gyroflow lens profile)");
  }
  LensProfile p;
  p.source = source;
  p.name = optional_string(root, "name", source);
  p.camera_brand = optional_string(root, "camera_brand", source);
  p.camera_model = optional_string(root, "camera_model", source);
  p.lens_model = optional_string(root, "lens_model", source);
  p.camera_setting = optional_string(root, "camera_setting", source);
  p.note = optional_string(root, "note", source);
  p.calibrated_by = optional_string(root, "calibrated_by", source);
  std::optional<int> w, h;
  dimension(root, "calib_dimension", source, true, w, h);
  p.calib_width = *w;
  p.calib_height = *h;
  dimension(root, "output_dimension", source, false, p.output_width, p.output_height);
  const auto rt = root.find("frame_readout_time");
  if (rt != root.end() && !rt->is_null()) {
    const double ms = number(*rt, "frame_readout_time", source);
    if (ms < 0.0 || ms > 1000.0) {
      fail(source, "frame_readout_time", "expected 0..1000 ms, got " + shown(*rt));
    }
    p.frame_readout_time_ms = ms;
  }
  const auto stretch = root.find("input_horizontal_stretch");
  if (stretch != root.end() && !stretch->is_null()) {
    const double s = number(*stretch, "input_horizontal_stretch", source);
    if (s != 0.0 && std::abs(s - 1.0) > 1e-9) {
      fail(source, "input_horizontal_stretch",
           "anamorphic profiles (stretch " + shown(*stretch) + ") are not supported");
    }
  }
  p.kind = model_kind(root, source);
  // Older profiles keep opencv_standard coefficients in calib_params.
  const auto calib = root.find("calib_params");
  const bool legacy_standard = p.kind == LensKind::kRadialTangential && calib != root.end() &&
                               calib->is_object() && calib->contains("camera_matrix") &&
                               !root.contains("distortion_model");
  if (legacy_standard) {
    read_params(*calib, "calib_params", p.kind, source, p);
  } else {
    const auto fp = root.find("fisheye_params");
    if (fp == root.end()) {
      fail(source, "fisheye_params",
           "missing; expected {\"camera_matrix\": ..., "
           "\"distortion_coeffs\": ...}");
    }
    read_params(*fp, "fisheye_params", p.kind, source, p);
  }
  p.document = root.dump();
  p.lens();  // the coefficients must make a lens (throws LensProfileError)
  return p;
}
}  // namespace

LensProfile read_lens_profile(const std::string& path) {
  // Gyroflow's profiles are a few kB; a larger file is not read (nor /dev/zero, nor a FIFO).
  constexpr engine::io::ReadLimit kLensProfileLimit{"lens profile", 4u << 20};
  std::string text;
  try {
    text = engine::io::read_file_bounded(path, kLensProfileLimit);
  } catch (const engine::io::InputError& e) {
    throw LensProfileError(e.what());
  }
  return parse_lens_profile(text, path);
}

std::string format_lens_profile(const LensProfile& p) {
  json root = p.document.empty() ? json::object() : json::parse(p.document);
  auto set_string = [&](const char* key, const std::string& v) {
    if (!v.empty() || root.contains(key)) {
      root[key] = v;
    }
  };
  set_string("name", p.name);
  set_string("camera_brand", p.camera_brand);
  set_string("camera_model", p.camera_model);
  set_string("lens_model", p.lens_model);
  set_string("camera_setting", p.camera_setting);
  set_string("note", p.note);
  set_string("calibrated_by", p.calibrated_by);
  root["calib_dimension"] = {{"w", p.calib_width}, {"h", p.calib_height}};
  if (p.output_width && p.output_height) {
    root["output_dimension"] = {{"w", *p.output_width}, {"h", *p.output_height}};
  }
  if (p.frame_readout_time_ms) {
    root["frame_readout_time"] = *p.frame_readout_time_ms;
  }
  root["distortion_model"] = to_string(p.kind);
  root["use_opencv_fisheye"] = p.kind == LensKind::kFisheye;
  root["use_opencv_standard"] = p.kind == LensKind::kRadialTangential;
  json params = root.contains("fisheye_params") && root["fisheye_params"].is_object()
                    ? root["fisheye_params"]
                    : json::object();
  json m = json::array();
  for (int r = 0; r < 3; ++r) {
    m.push_back({p.camera_matrix(r, 0), p.camera_matrix(r, 1), p.camera_matrix(r, 2)});
  }
  params["camera_matrix"] = m;
  params["distortion_coeffs"] = p.distortion_coeffs;
  if (p.rms_error) {
    params["RMS_error"] = *p.rms_error;
  }
  // The coefficients now live in fisheye_params with an explicit distortion_model, as newer
  // Gyroflow profiles keep them; a legacy calib_params copy would be read instead of them.
  root["fisheye_params"] = params;
  root.erase("calib_params");
  return root.dump(2) + "\n";
}

void write_lens_profile(const std::string& path, const LensProfile& profile, Overwrite policy) {
  write_file_safely(path, format_lens_profile(profile), policy);
}

LensProfile lens_profile_from_model(const LensModel& lens, const std::string& name) {
  LensProfile p;
  p.source = name;
  p.name = name;
  p.camera_brand = "dvs";
  p.camera_model = "synthetic";
  p.lens_model = to_string(lens.kind());
  p.kind = lens.kind();
  const Intrinsics& k = lens.intrinsics();
  p.calib_width = k.width;
  p.calib_height = k.height;
  p.camera_matrix << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  const auto& d = lens.coeffs();
  if (lens.kind() == LensKind::kFisheye) {
    p.distortion_coeffs = {d[0], d[1], d[2], d[3]};
  } else if (lens.kind() == LensKind::kRadialTangential) {
    p.distortion_coeffs = {d[0], d[1], d[2], d[3], d[4]};
  } else {
    p.kind = LensKind::kRadialTangential;  // a pinhole is opencv_standard with zeros
    p.distortion_coeffs = {0, 0, 0, 0, 0};
  }
  return p;
}

}  // namespace dvs::core
