#include "dvs/core/sensors/sensor_log.hpp"

#include <stdexcept>
#include <utility>

namespace dvs::core {

Intrinsics Intrinsics::scaled_to(int w, int h) const {
  if (w <= 0 || h <= 0 || (width == w && height == h)) {
    return *this;
  }
  const double sx = static_cast<double>(w) / width;
  const double sy = static_cast<double>(h) / height;
  return {fx * sx, fy * sy, cx * sx, cy * sy, w, h};
}

SensorLog SensorLog::scaled_to(int w, int h) const& {
  return SensorLog(*this).scaled_to(w, h);
}

SensorLog SensorLog::scaled_to(int w, int h) && {
  if (intrinsics && w > 0 && h > 0 && (intrinsics->width != w || intrinsics->height != h)) {
    const double sx = static_cast<double>(w) / intrinsics->width;
    const double sy = static_cast<double>(h) / intrinsics->height;
    for (OisSample& s : ois) {
      s.ox *= sx;
      s.oy *= sy;
    }
    intrinsics = intrinsics->scaled_to(w, h);
  }
  return std::move(*this);
}

SensorLog SensorLog::shifted_by(TimeNs ns) const& {
  return SensorLog(*this).shifted_by(ns);
}

SensorLog SensorLog::shifted_by(TimeNs ns) && {
  for (GyroSample& g : gyro) {
    if (__builtin_add_overflow(g.t_ns, ns, &g.t_ns)) {
      throw std::runtime_error(source + ": the time offset moves a gyro time outside int64 ns");
    }
  }
  for (OisSample& s : ois) {
    if (__builtin_add_overflow(s.t_ns, ns, &s.t_ns)) {
      throw std::runtime_error(source + ": the time offset moves an OIS time outside int64 ns");
    }
  }
  return std::move(*this);
}

}  // namespace dvs::core
