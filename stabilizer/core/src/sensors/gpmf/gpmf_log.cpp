// GPMF telemetry -> the log open_recording applies (FORMATS.md (h)).
#include "dvs/core/sensors/gpmf_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dvs::core {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

Eigen::Matrix3d mtrx_or_identity(const GpmfSeries& s) {
  return s.mtrx.value_or(Eigen::Matrix3d::Identity());
}

// The median of the positive values of a 1-element series; nullopt when it has none.
std::optional<double> median_positive(const GpmfSeries* s) {
  if (s == nullptr) {
    return std::nullopt;
  }
  std::vector<double> v;
  for (const double x : s->values) {
    if (x > 0.0) {
      v.push_back(x);
    }
  }
  if (v.empty()) {
    return std::nullopt;
  }
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

EmbeddedLog gpmf_embedded_log(const GpmfTelemetry& t) {
  EmbeddedLog e;
  e.format = "GoPro GPMF";
  const GpmfSeries& gyro = *t.find("GYRO");
  const GpmfClock clock = fit_gpmf_clock(t, gyro);
  const GpmfAxisMap axes = gpmf_axis_map(t);
  e.camera_from_file = axes.camera_from_file;
  e.axis_source = axes.source;
  const std::string model = gpmf_camera_model(t);
  e.metadata["camera"] = model;
  e.metadata["gyro_stream"] = gyro.name;
  e.metadata["gyro_rate_hz"] = fixed(clock.rate_hz(), 3);
  e.metadata["gyro_clock"] =
      std::string(clock.from_stmp ? "STMP" : "MP4 payload times") + ", " +
      std::to_string(clock.boundaries_used) + " of " + std::to_string(clock.boundaries_total) +
      " payload boundaries, residual rms " + fixed(clock.rms_residual_ns / 1e6, 3) + " ms, max " +
      fixed(clock.max_residual_ns / 1e6, 3) + " ms";

  e.log.source = t.source;
  e.log.gyro.reserve(gyro.count());
  for (std::size_t i = 0; i < gyro.count(); ++i) {
    GyroSample g;
    g.t_ns = clock.sample_time_ns(i);
    g.omega = Eigen::Vector3d(gyro.values[3 * i], gyro.values[3 * i + 1], gyro.values[3 * i + 2]);
    e.log.gyro.push_back(g);
  }

  if (const GpmfSeries* accl = t.find("ACCL"); accl != nullptr && accl->count() > 1) {
    const GpmfClock ac = fit_gpmf_clock(t, *accl);
    e.metadata["accel_rate_hz"] = fixed(ac.rate_hz(), 3);
    // Into the gyro's stored columns: both MTRX map their columns to the same ORIO frame.
    const Eigen::Matrix3d to_gyro = mtrx_or_identity(gyro).transpose() * mtrx_or_identity(*accl);
    constexpr double kStandardGravity = 9.80665;
    e.accel.reserve(e.log.gyro.size());
    for (const GyroSample& g : e.log.gyro) {
      // Linear interpolation at the gyro's time (clamped at the ends).
      const double u = (static_cast<double>(g.t_ns) - ac.t0_ns) / ac.period_ns - 1.0;
      const double uc = std::clamp(u, 0.0, static_cast<double>(accl->count() - 1));
      const auto i0 = std::min(static_cast<std::size_t>(uc), accl->count() - 2);
      const double f = uc - static_cast<double>(i0);
      Eigen::Vector3d a;
      for (int c = 0; c < 3; ++c) {
        a[c] = (1.0 - f) * accl->values[3 * i0 + c] + f * accl->values[3 * (i0 + 1) + c];
      }
      e.accel.push_back(to_gyro * a / kStandardGravity);
    }
  }

  // Readout: the per-frame SROT stream (HERO7), else the udta setting (MAX, HERO8 on), in ms.
  std::optional<double> srot_ms = median_positive(t.find("SROT"));
  std::string srot_source = "GPMF SROT stream";
  if (!srot_ms) {
    if (const auto it = t.settings.find("SROT"); it != t.settings.end()) {
      const double v = std::atof(it->second.c_str());
      if (v > 0.0 && v < 1000.0) {
        srot_ms = v;
        srot_source = "udta GPMF SROT";
      }
    }
  }
  if (srot_ms) {
    e.readout_ns = std::llround(*srot_ms * 1e6);
    e.metadata["readout"] = fixed(*srot_ms, 3) + " ms (" + srot_source + ")";
  }
  if (const GpmfSeries* shut = t.find("SHUT")) {
    for (const double s : shut->values) {
      e.exposure_ns.push_back(std::llround(std::max(0.0, s) * 1e9));
    }
  }

  const auto vfov = t.settings.find("VFOV");
  const std::string mode = vfov != t.settings.end() ? vfov->second : std::string();
  if (mode == "L") {
    e.lens_hint = "GoPro Linear mode (VFOV L): the camera undistorts, a pinhole is right";
  } else {
    e.lens_hint = "GoPro " +
                  (mode.empty() ? std::string("lens mode not recorded (Wide by default)")
                                : "lens mode VFOV '" + mode + "'") +
                  ": the wide modes are fisheye";
  }
  const GpmfStabilization st = gpmf_stabilization(t);
  e.in_camera_stabilized = st.in_camera;
  e.in_camera_evidence = st.evidence;
  e.metadata["in_camera_stabilization"] = st.evidence;
  if (st.undoable) {
    const GpmfUndo u = undo_in_camera_stabilization(t, e);
    if (u.done) {
      e.in_camera_stabilized = false;
      e.axis_source += "; in-camera stabilization undone from CORI/IORI";
      e.metadata["in_camera_stabilization"] =
          st.evidence + "; undone: the log is the picture's motion (CORI/gyro lag " +
          fixed(u.lag_ms, 0) + " ms, correlation " + fixed(u.correlation[0], 3) + ", " +
          fixed(u.correlation[1], 3) + ", " + fixed(u.correlation[2], 3) + ")";
      e.metadata["readout"] = "0 (corrected in the camera)";
      e.metadata["gyro_rate_hz"] = fixed(1e9 / fit_gpmf_clock(t, *t.find("CORI")).period_ns, 3) +
                                   " (the picture's orientation per frame; the body gyro " +
                                   fixed(clock.rate_hz(), 3) + " Hz)";
      e.warnings.push_back(t.source + ": stabilized in the camera (" + st.evidence +
                           "); undone from its CORI/IORI streams, dvs smooths what is left");
      return e;
    }
    e.in_camera_evidence += "; not undone: " + u.why_not;
  }
  if (st.in_camera) {
    e.how_to_avoid =
        "turn off the camera's stabilization before filming (HERO7 and later: HyperSmooth off; "
        "MAX: HyperSmooth / Horizon Leveling off; in GoPro Quik: Preferences > Stabilization)";
  }
  return e;
}

}  // namespace dvs::core
