#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/sensors/text_fields.hpp"

namespace dvs::core {
namespace fs = std::filesystem;
namespace {

std::vector<std::string_view> expect_columns(std::string_view line, std::size_t n,
                                             const LineRef& at, const char* layout) {
  auto fields = split_auto(line);
  if (fields.size() != n) {
    throw_format_error(at, std::to_string(n) + " columns (" + layout + ")",
                       std::to_string(fields.size()) + " columns");
  }
  return fields;
}

// The one file in `folder` whose name contains `tag` (and ends with `ext` when given).
std::string find_one(const std::string& folder, const std::string& tag, const std::string& ext,
                     bool required) {
  std::vector<std::string> hits;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.find(tag) != std::string::npos &&
        (ext.empty() || e.path().extension() == ext)) {
      hits.push_back(e.path().string());
    }
  }
  if (ec) {
    throw SensorFormatError(folder, 0, "a readable dataset folder", ec.message());
  }
  if (hits.size() > 1) {
    throw SensorFormatError(folder, 0, "one *" + tag + "* file",
                            std::to_string(hits.size()) + " of them");
  }
  if (hits.empty()) {
    if (required) {
      throw SensorFormatError(folder, 0, "a *" + tag + "*" + ext + " file", "none");
    }
    return {};
  }
  return hits.front();
}

std::vector<std::string> list_flo(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return out;
  }
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".flo") {
      out.push_back(e.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

PaperFrameRow parse_paper_frame_line(std::string_view line, const LineRef& at) {
  const auto f = expect_columns(line, 7, at,
                                "frame time ns, exposure ns, lens position, readout ns, "
                                "frame time in OIS clock ns, zoom, frame id");
  PaperFrameRow r;
  r.t_ns = parse_decimal_scaled(f[0], 0, at, "frame time in ns");
  r.exposure_ns = parse_decimal_scaled(f[1], 0, at, "exposure in ns");
  r.lens_position = parse_finite_double(f[2], at, "lens position");
  r.readout_ns = parse_decimal_scaled(f[3], 0, at, "rolling-shutter readout in ns");
  r.t_ois_clock_ns = parse_decimal_scaled(f[4], 0, at, "frame time in the OIS clock in ns");
  r.zoom = parse_finite_double(f[5], at, "zoom");
  r.frame_id = parse_int64(f[6], at, "frame id");
  if (r.exposure_ns < 0 || r.readout_ns < 0) {
    throw_format_error(at, "non-negative exposure and readout",
                       std::string(f[1]) + ", " + std::string(f[3]));
  }
  return r;
}

GyroSample parse_paper_gyro_line(std::string_view line, const LineRef& at,
                                 const Eigen::Matrix3d& axis_map) {
  const auto f = expect_columns(line, 6, at, "t us, wx, wy, wz, another time, frame id");
  GyroSample s;
  s.t_ns = parse_decimal_scaled(f[0], 3, at, "gyro time in us");
  // Braced init parses left to right, so the first bad field is the one reported.
  const Eigen::Vector3d raw{parse_finite_double(f[1], at, "wx in rad/s"),
                            parse_finite_double(f[2], at, "wy in rad/s"),
                            parse_finite_double(f[3], at, "wz in rad/s")};
  parse_finite_double(f[4], at, "second time column");
  parse_int64(f[5], at, "frame id");
  s.omega = axis_map * raw;
  return s;
}

PaperOisRow parse_paper_ois_line(std::string_view line, const LineRef& at) {
  const auto f = expect_columns(line, 4, at, "frame id, ox px, oy px, t ns in the OIS clock");
  PaperOisRow r;
  r.frame_id = parse_int64(f[0], at, "frame id");
  r.ox = parse_finite_double(f[1], at, "OIS offset x in px");
  r.oy = parse_finite_double(f[2], at, "OIS offset y in px");
  r.t_ois_clock_ns = parse_decimal_scaled(f[3], 0, at, "OIS time in ns");
  return r;
}

OisSample paper_ois_to_log(const PaperOisRow& row, const std::vector<PaperFrameRow>& frames,
                           const PaperDatasetOptions& options, const LineRef& at) {
  // Clock offset of the row's frame; the nearest frame in OIS time when the id is not logged.
  const PaperFrameRow* ref = nullptr;
  for (const auto& f : frames) {
    if (f.frame_id == row.frame_id) {
      ref = &f;
      break;
    }
  }
  if (ref == nullptr) {
    for (const auto& f : frames) {
      // In double: the int64 difference of two arbitrary times can overflow.
      const auto distance = [&](const PaperFrameRow& x) {
        return std::fabs(static_cast<double>(x.t_ois_clock_ns) -
                         static_cast<double>(row.t_ois_clock_ns));
      };
      if (ref == nullptr || distance(f) < distance(*ref)) {
        ref = &f;
      }
    }
  }
  OisSample s;
  TimeNs clock_offset = 0;
  if ((ref != nullptr && __builtin_sub_overflow(ref->t_ns, ref->t_ois_clock_ns, &clock_offset)) ||
      __builtin_add_overflow(row.t_ois_clock_ns, clock_offset, &s.t_ns)) {
    throw_format_error(at, "an OIS time that stays within int64 ns on the gyro clock", "overflow");
  }
  const double scale = options.intrinsics.width / options.active_array_width;
  s.ox = row.ox * scale;
  s.oy = row.oy * scale;
  return s;
}

std::string paper_dataset_video(const std::string& folder) {
  return find_one(folder, "", ".mp4", false);
}

PaperDataset read_paper_dataset(const std::string& folder, const PaperDatasetOptions& options,
                                SensorWarnings* warnings) {
  if (!(options.active_array_width > 0.0) || options.intrinsics.width <= 0) {
    throw SensorFormatError(folder, 0, "options with positive active-array and frame widths", "");
  }
  PaperDataset out;
  SensorLogBuilder builder(folder, options.limits, warnings);
  const std::string frame_path = find_one(folder, "frame", ".txt", true);
  const std::string gyro_path = find_one(folder, "gyro", "", true);
  const std::string ois_path = find_one(folder, "ois", ".txt", false);
  out.files_read = {frame_path, gyro_path};
  if (!ois_path.empty()) {
    out.files_read.push_back(ois_path);
  }

  for_each_line(frame_path, options.limits, [&](std::string_view line, std::size_t n) {
    const LineRef at{&frame_path, n};
    if (trim(line).empty()) {
      return;
    }
    PaperFrameRow r = parse_paper_frame_line(line, at);
    FrameTiming f;
    if (__builtin_sub_overflow(r.t_ns, r.exposure_ns / 2, &f.t_start_ns)) {
      throw_format_error(at, "a frame start (time - exposure/2) within int64 ns", "overflow");
    }
    f.exposure_ns = r.exposure_ns;
    f.readout_ns = r.readout_ns;
    if (builder.add_frame(f, at)) {
      out.frame_rows.push_back(r);
    }
  });
  if (out.frame_rows.empty()) {
    throw SensorFormatError(frame_path, 0, "at least one frame row", "none");
  }
  for_each_line(gyro_path, options.limits, [&](std::string_view line, std::size_t n) {
    const LineRef at{&gyro_path, n};
    if (!trim(line).empty()) {
      builder.add_gyro(parse_paper_gyro_line(line, at, options.axis_map), at);
    }
  });
  if (builder.gyro_count() == 0) {
    throw SensorFormatError(gyro_path, 0, "at least one gyro row", "none");
  }
  if (!ois_path.empty()) {
    for_each_line(ois_path, options.limits, [&](std::string_view line, std::size_t n) {
      const LineRef at{&ois_path, n};
      if (!trim(line).empty()) {
        builder.add_ois(
            paper_ois_to_log(parse_paper_ois_line(line, at), out.frame_rows, options, at), at);
      }
    });
  }
  builder.set_intrinsics(options.intrinsics);
  out.log = builder.take();
  out.video_path = paper_dataset_video(folder);
  out.flow_forward = list_flo(folder + "/flo");
  out.flow_backward = list_flo(folder + "/flo_back");
  return out;
}

}  // namespace dvs::core
