// Undoing a GoPro MAX's in-camera stabilization: the picture's orientation is the body's (CORI,
// the camera's own integration of its gyro) composed with the image correction (IORI) the camera
// applied, P = CORI x IORI (telemetry-parser composes them the same way; of C x I, I x C,
// C x I* and I* x C only the first two leave the picture nearly still under dvs_sync's fit, 1.76
// px against 1.755 px with no rotation, where the body alone predicts 3.66 px and the
// conjugates 6.4 px). The log dvs then stabilizes is the picture's motion, so dvs smooths what is
// left of it instead of stabilizing the body a second time (FORMATS.md (h)).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dvs/core/sensors/gpmf_log.hpp"

namespace dvs::core {
namespace {

Eigen::Quaterniond quat(const GpmfSeries& s, std::size_t i) {
  const double* v = &s.values[4 * i];  // w, x, y, z
  return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
}

// The body rate over a step from a to b: 2 vec(a* b) / dt, in the quaternions' own axes.
Eigen::Vector3d step_rate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double dt_s) {
  Eigen::Quaterniond d = a.conjugate() * b;
  if (d.w() < 0) {
    d.coeffs() = -d.coeffs();
  }
  return 2.0 * d.vec() / dt_s;
}

double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

GpmfUndo undo_in_camera_stabilization(const GpmfTelemetry& t, EmbeddedLog& e) {
  GpmfUndo u;
  const GpmfSeries* cori = t.find("CORI");
  const GpmfSeries* iori = t.find("IORI");
  if (cori == nullptr || iori == nullptr || cori->count() < 3 || iori->count() < 3) {
    u.why_not = "no CORI/IORI streams";
    return u;
  }
  const std::size_t n = std::min(cori->count(), iori->count());
  // CORI j is frame j; on its own clock sample j is at t0 + j p.
  const GpmfClock cc = fit_gpmf_clock(t, *cori);
  std::vector<double> tc(n);
  for (std::size_t j = 0; j < n; ++j) {
    tc[j] = cc.t0_ns + static_cast<double>(j) * cc.period_ns;
  }
  // CORI's quaternion axes are the gyro's stored columns with the second negated (measured on
  // max-heromode.mp4: CORI's rates follow (c0, -c1, c2) with correlation 0.998, 0.998, 0.995
  // at the best lag); checked again for every file below before anything is undone.
  const Eigen::Vector3d s(1.0, -1.0, 1.0);
  std::vector<Eigen::Vector3d> wc(n - 1);
  for (std::size_t j = 0; j + 1 < n; ++j) {
    wc[j] = step_rate(quat(*cori, j), quat(*cori, j + 1), (tc[j + 1] - tc[j]) * 1e-9);
  }
  // Prefix integral of the stored gyro columns: sample i acts over (t_{i-1}, t_i].
  const std::vector<GyroSample>& g = e.log.gyro;
  std::vector<Eigen::Vector3d> cum(g.size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 1; i < g.size(); ++i) {
    cum[i] = cum[i - 1] + g[i].omega * (static_cast<double>(g[i].t_ns - g[i - 1].t_ns) * 1e-9);
  }
  auto integral_at = [&](double tn) {
    const auto it = std::lower_bound(g.begin(), g.end(), tn, [](const GyroSample& a, double v) {
      return static_cast<double>(a.t_ns) < v;
    });
    const std::size_t i =
        std::clamp<std::size_t>(static_cast<std::size_t>(it - g.begin()), 1, g.size() - 1);
    const double f =
        (tn - static_cast<double>(g[i - 1].t_ns)) / static_cast<double>(g[i].t_ns - g[i - 1].t_ns);
    return Eigen::Vector3d(cum[i - 1] + std::clamp(f, 0.0, 1.0) * (cum[i] - cum[i - 1]));
  };
  // The lag of CORI behind the gyro's clock: the best correlation in +-100 ms.
  double best = -1e9;
  for (int lag_ms = -100; lag_ms <= 100; ++lag_ms) {
    std::vector<double> a[3], b[3];
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const double t0 = tc[j] + lag_ms * 1e6, t1 = tc[j + 1] + lag_ms * 1e6;
      if (t0 < static_cast<double>(g.front().t_ns) || t1 > static_cast<double>(g.back().t_ns)) {
        continue;
      }
      const Eigen::Vector3d mean = (integral_at(t1) - integral_at(t0)) / ((t1 - t0) * 1e-9);
      for (int k = 0; k < 3; ++k) {
        a[k].push_back(wc[j][k]);
        b[k].push_back(s[k] * mean[k]);
      }
    }
    if (a[0].size() < n / 2) {
      continue;
    }
    const Eigen::Vector3d c(correlation(a[0], b[0]), correlation(a[1], b[1]),
                            correlation(a[2], b[2]));
    if (c.sum() > best) {
      best = c.sum();
      u.lag_ms = lag_ms;
      u.correlation = c;
    }
  }
  if (u.correlation.minCoeff() < 0.9) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "CORI does not follow the gyro (correlation %.3f, %.3f, %.3f at the best lag); "
                  "the correction cannot be placed on the gyro's clock",
                  u.correlation[0], u.correlation[1], u.correlation[2]);
    u.why_not = buf;
    return u;
  }
  // The picture's orientation at frame j is P_j = CORI_j x IORI_j: its motion is what is left to
  // stabilize. Per frame only: the camera's warp removed the motion within a frame (and the
  // rolling shutter), so the body's gyro between frames is not the picture's. Measured on
  // max-heromode.mp4 (HF image motion at equal scale, input 0.351 px): this log with the Gaussian
  // predictor 0.320 px; the body gyro turned into the image frame plus IORI's rate, at the gyro's
  // 197 Hz, 0.438 px (it puts back the within-frame motion the camera removed).
  std::vector<GyroSample> out;
  out.reserve(n);
  for (std::size_t j = 0; j + 1 < n; ++j) {
    if (j == 0) {
      // A sample at frame 0 itself, so the log covers it (its rate acts before frame 0 and only
      // sets where the integration starts).
      out.push_back({std::llround(tc[0]), Eigen::Vector3d::Zero()});
    }
    const Eigen::Quaterniond a = quat(*cori, j) * quat(*iori, j);
    const Eigen::Quaterniond b = quat(*cori, j + 1) * quat(*iori, j + 1);
    GyroSample p;
    p.t_ns = std::llround(tc[j + 1]);
    p.omega = s.cwiseProduct(step_rate(a, b, (tc[j + 1] - tc[j]) * 1e-9));
    out.push_back(p);
  }
  if (out.size() < 2) {
    u.why_not = "the correction's frames do not overlap the gyro";
    return u;
  }
  e.log.gyro = std::move(out);
  if (!e.accel.empty()) {
    e.accel.clear();  // at the body's times; horizon lock would need it re-timed and turned too
    e.warnings.push_back(t.source + ": accelerometer dropped with the in-camera correction undone");
  }
  e.readout_ns = 0;  // the camera's warp corrected the rolling shutter too
  u.done = true;
  return u;
}

}  // namespace dvs::core
