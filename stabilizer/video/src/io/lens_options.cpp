#include "dvs/video/lens_options.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace dvs::video {

core::LensModel lens_option(const std::string& file, int w, int h) {
  try {
    return core::read_lens_profile(file).lens_for_frame(w, h);
  } catch (const core::LensProfileError& e) {
    throw std::runtime_error(std::string("--lens: ") + e.what());
  }
}

std::string lens_profile_named_by_log(const core::Recording& recording) {
  const std::string& name = recording.lens_profile;
  const std::string suffix = ".json";
  if (name.size() <= suffix.size() ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return {};
  }
  std::error_code ec;
  const std::filesystem::path given(name);
  const std::filesystem::path beside =
      std::filesystem::path(recording.sensor_path).parent_path() / given;
  for (const std::filesystem::path& p : {given.is_absolute() ? given : beside, given}) {
    if (std::filesystem::is_regular_file(p, ec)) {
      return p.string();
    }
  }
  return {};
}

core::LensOutput lens_output_option(const std::string& name) {
  if (name == "pinhole") {
    return core::LensOutput::kPinhole;
  }
  if (name == "same") {
    return core::LensOutput::kSameLens;
  }
  throw std::invalid_argument("--lens-output: expected pinhole or same, got '" + name + "'");
}

core::horizon::HorizonLockOptions horizon_lock_option(const std::string& degrees) {
  core::horizon::HorizonLockOptions o;
  if (degrees.empty()) {
    return o;
  }
  double d = 0.0;
  try {
    std::size_t pos = 0;
    d = std::stod(degrees, &pos);
    if (pos != degrees.size()) {
      throw std::invalid_argument("trailing characters");
    }
  } catch (const std::exception&) {
    throw std::invalid_argument("--horizon-lock: expected a roll in degrees, got '" + degrees +
                                "'");
  }
  if (!(std::abs(d) <= 45.0)) {
    throw std::invalid_argument("--horizon-lock: the roll must be within +-45 degrees, got " +
                                degrees);
  }
  o.roll_rad = d * M_PI / 180.0;
  return o;
}

std::vector<core::horizon::AccelSample> accel_samples(const core::Recording& r) {
  std::vector<core::horizon::AccelSample> out;
  if (r.accel.empty()) {
    return out;
  }
  if (r.accel.size() != r.log.gyro.size()) {
    throw std::runtime_error(r.sensor_path + ": " + std::to_string(r.accel.size()) +
                             " accelerometer samples for " + std::to_string(r.log.gyro.size()) +
                             " gyro samples (expected one per gyro row)");
  }
  out.reserve(r.accel.size());
  for (std::size_t i = 0; i < r.accel.size(); ++i) {
    out.push_back({r.log.gyro[i].t_ns, r.accel[i]});
  }
  return out;
}

int undistort_to_pinhole(const core::LensModel& lens, double& x, double& y) {
  const core::Unprojection u = lens.unproject({x, y});
  if (!u.converged || !(u.ray.z() > 1e-9)) {
    return 1;
  }
  const core::Intrinsics& k = lens.intrinsics();
  x = k.fx * u.ray.x() / u.ray.z() + k.cx;
  y = k.fy * u.ray.y() / u.ray.z() + k.cy;
  return 0;
}

}  // namespace dvs::video
