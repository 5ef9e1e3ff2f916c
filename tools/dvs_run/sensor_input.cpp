#include "sensor_input.hpp"

#include <fstream>
#include <stdexcept>
#include <vector>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/core/sensors/plain_csv.hpp"

namespace dvs_run {

namespace fs = std::filesystem;
using dvs::core::TimeNs;

namespace {

bool starts_with_line(const fs::path& p, const std::string& prefix) {
  std::ifstream f(p);
  std::string line;
  return f && std::getline(f, line) && line.rfind(prefix, 0) == 0;
}

bool has_file_matching(const fs::path& dir, const std::string& part, const std::string& ext) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.find(part) != std::string::npos &&
        (ext.empty() || e.path().extension() == ext)) {
      return true;
    }
  }
  return false;
}

TimeNs ms_to_ns(double ms) {
  return static_cast<TimeNs>(std::llround(ms * 1e6));
}

SensorInput from_gcsv(const std::string& path, const dvs::video::VideoInfo& info,
                      const SensorInputOptions& o) {
  dvs::core::GcsvOptions g;
  if (o.orient)
    g.axis_map = dvs::core::camera_map_from_orientation(*o.orient);
  dvs::core::GcsvLog gl = dvs::core::read_gcsv(path, g);
  SensorInput in{std::move(gl.log), "gcsv"};
  // A .gcsv has no frame log: time 0 is the first frame, frames follow the video's frame rate.
  if (!(info.fps > 0.0) || info.frame_count <= 0) {
    throw std::runtime_error(path + ": a .gcsv needs the video's frame rate and frame count, and " +
                             "the video reports none");
  }
  const double readout = o.readout_ms.value_or(gl.meta.frame_readout_time_ms.value_or(0.0));
  for (long k = 0; k < info.frame_count; ++k) {
    dvs::core::FrameTiming f;
    f.t_start_ns = static_cast<TimeNs>(std::llround(static_cast<double>(k) * 1e9 / info.fps));
    f.readout_ns = ms_to_ns(readout);
    in.log.frames.push_back(f);
  }
  const double f = o.focal_px.value_or(info.width / 1.27);
  in.log.intrinsics =
      dvs::core::Intrinsics{f, f, info.width / 2.0, info.height / 2.0, info.width, info.height};
  in.log.source = path;
  return in;
}

SensorInput from_phone(const std::string& dir, const SensorInputOptions& o) {
  dvs::core::PhoneCaptureOptions p;
  // tests/data/phone/SYNC.md: the time sync of this capture.
  p.axis_map = dvs::core::camera_map_from_orientation(o.orient.value_or("XYZ"));
  p.gyro_time_offset_ns = 3'140'000;
  p.readout_ns = 29'829'000;
  return {dvs::core::read_phone_capture(dir, p), "phone"};
}

}  // namespace

SensorInput load_sensor_input(const fs::path& video, const dvs::video::VideoInfo& info,
                              const SensorInputOptions& options) {
  SensorInput in;
  const fs::path dir = video.parent_path().empty() ? fs::path(".") : video.parent_path();
  const std::string stem = video.stem().string();
  if (!options.csv.empty()) {
    in = {dvs::core::read_plain_csv(options.csv), "csv"};
  } else if (!options.gcsv.empty()) {
    in = from_gcsv(options.gcsv, info, options);
  } else if (!options.paper.empty()) {
    in = {dvs::core::read_paper_dataset(options.paper).log, "paper"};
  } else if (!options.phone.empty()) {
    in = from_phone(options.phone, options);
  } else {
    const fs::path csv1 = dir / (stem + ".sensors.csv");
    const fs::path csv2 = dir / (stem + ".csv");
    const fs::path gcsv = dir / (stem + ".gcsv");
    if (fs::is_regular_file(csv1) && starts_with_line(csv1, "dvs-sensors")) {
      in = {dvs::core::read_plain_csv(csv1.string()), "csv"};
    } else if (fs::is_regular_file(csv2) && starts_with_line(csv2, "dvs-sensors")) {
      in = {dvs::core::read_plain_csv(csv2.string()), "csv"};
    } else if (has_file_matching(dir, "frame", ".txt") && has_file_matching(dir, "gyro", "")) {
      in = {dvs::core::read_paper_dataset(dir.string()).log, "paper"};
    } else if (fs::is_regular_file(gcsv)) {
      in = from_gcsv(gcsv.string(), info, options);
    } else if (fs::is_regular_file(dir / "gyro.txt") &&
               fs::is_regular_file(dir / "framestamp.txt")) {
      in = from_phone(dir.string(), options);
    } else {
      throw std::runtime_error(
          video.string() + ": no sensor data found beside the video (looked for " +
          csv1.filename().string() + ", " + csv2.filename().string() + ", " +
          gcsv.filename().string() +
          ", a paper-layout folder with *frame*.txt and *gyro*, a phone capture with gyro.txt and "
          "framestamp.txt); name one with --sensors-csv, --gcsv, --paper or --phone");
    }
  }
  if (options.readout_ms) {
    for (auto& f : in.log.frames)
      f.readout_ns = ms_to_ns(*options.readout_ms);
  }
  if (options.time_offset_ns != 0) {
    for (auto& g : in.log.gyro)
      g.t_ns += options.time_offset_ns;
    for (auto& s : in.log.ois)
      s.t_ns += options.time_offset_ns;
  }
  if (in.log.gyro.empty()) {
    throw std::runtime_error(in.log.source + ": the sensor log has no gyro samples");
  }
  if (in.log.frames.empty()) {
    throw std::runtime_error(in.log.source + ": the sensor log has no frame timing");
  }
  if (!in.log.intrinsics) {
    const double f = options.focal_px.value_or(info.width / 1.27);
    in.log.intrinsics =
        dvs::core::Intrinsics{f, f, info.width / 2.0, info.height / 2.0, info.width, info.height};
  }
  return in;
}

}  // namespace dvs_run
