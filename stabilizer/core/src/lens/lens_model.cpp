#include "dvs/core/lens/lens_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace dvs::core {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Radial-tangential rays are scanned for a fold up to r = tan(87.1 deg); beyond it the plane
// Z = 1 is too oblique to matter for any video lens of this model.
constexpr double kRadTanScanLimit = 20.0;

void check_intrinsics(const Intrinsics& k) {
  if (k.width <= 0 || k.height <= 0 || !(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.fx) ||
      !std::isfinite(k.fy) || !std::isfinite(k.cx) || !std::isfinite(k.cy)) {
    throw std::invalid_argument(
        "lens model: need width, height > 0 and finite fx, fy > 0, cx, cy; got " +
        std::to_string(k.width) + "x" + std::to_string(k.height) + " f " + std::to_string(k.fx) +
        ", " + std::to_string(k.fy));
  }
}

// The first radius in (0, limit] where the derivative of a radial map turns non-positive (found
// by a scan, then bisection); `limit` when it never does.
template <typename Derivative>
double first_fold(Derivative&& derivative, double limit) {
  constexpr int kSteps = 4000;
  double previous = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double r = limit * i / kSteps;
    if (!(derivative(r) > 0.0)) {
      double lo = previous, hi = r;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (derivative(mid) > 0.0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = r;
  }
  return limit;
}

}  // namespace

const char* to_string(LensKind kind) {
  switch (kind) {
    case LensKind::kPinhole:
      return "pinhole";
    case LensKind::kFisheye:
      return "opencv_fisheye";
    case LensKind::kRadialTangential:
      return "opencv_standard";
  }
  return "unknown";
}

LensModel LensModel::pinhole(const Intrinsics& k) {
  LensModel m;
  m.kind_ = LensKind::kPinhole;
  m.k_ = k;
  m.validate_and_find_limit();
  return m;
}

LensModel LensModel::fisheye(const Intrinsics& k, const std::array<double, 4>& coeffs) {
  LensModel m;
  m.kind_ = LensKind::kFisheye;
  m.k_ = k;
  std::copy(coeffs.begin(), coeffs.end(), m.d_.begin());
  m.validate_and_find_limit();
  return m;
}

LensModel LensModel::radial_tangential(const Intrinsics& k, const std::array<double, 5>& coeffs) {
  LensModel m;
  m.kind_ = LensKind::kRadialTangential;
  m.k_ = k;
  m.d_ = coeffs;
  m.validate_and_find_limit();
  return m;
}

void LensModel::validate_and_find_limit() {
  check_intrinsics(k_);
  for (double c : d_) {
    if (!std::isfinite(c)) {
      throw std::invalid_argument("lens model: non-finite distortion coefficient");
    }
  }
  switch (kind_) {
    case LensKind::kPinhole:
      valid_radius_ = std::numeric_limits<double>::infinity();
      break;
    case LensKind::kFisheye:
      valid_radius_ = first_fold(
          [this](double t) {
            double d = 0.0;
            fisheye_theta_d(t, &d);
            return d;
          },
          kPi);
      break;
    case LensKind::kRadialTangential:
      valid_radius_ = first_fold(
          [this](double r) {
            const double r2 = r * r;
            return 1.0 + r2 * (3.0 * d_[0] + r2 * (5.0 * d_[1] + r2 * 7.0 * d_[4]));
          },
          kRadTanScanLimit);
      break;
  }
  // A fold this close to the axis (about 3 degrees) is a broken calibration, not a lens.
  if (!(valid_radius_ > 0.05)) {
    throw std::invalid_argument("lens model: the distortion folds back within " +
                                std::to_string(valid_radius_) + " of the centre");
  }
}

LensModel LensModel::scaled_to(int w, int h) const {
  if (w <= 0 || h <= 0) {
    throw std::invalid_argument("lens model: cannot scale to " + std::to_string(w) + "x" +
                                std::to_string(h));
  }
  LensModel m = *this;
  const double sx = static_cast<double>(w) / k_.width;
  const double sy = static_cast<double>(h) / k_.height;
  m.k_ = {k_.fx * sx, k_.fy * sy, k_.cx * sx, k_.cy * sy, w, h};
  return m;
}

LensModel LensModel::zoomed(double zoom) const {
  if (!(zoom > 0.0) || !std::isfinite(zoom)) {
    throw std::invalid_argument("lens model: zoom must be positive");
  }
  LensModel m = *this;
  m.k_.fx *= zoom;
  m.k_.fy *= zoom;
  return m;
}

LensModel LensModel::shifted(double dx, double dy) const {
  LensModel m = *this;
  m.k_.cx += dx;
  m.k_.cy += dy;
  return m;
}

double LensModel::fisheye_theta_d(double theta, double* derivative) const {
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (d_[0] + t2 * (d_[1] + t2 * (d_[2] + t2 * d_[3])));
  if (derivative) {
    *derivative =
        1.0 + t2 * (3.0 * d_[0] + t2 * (5.0 * d_[1] + t2 * (7.0 * d_[2] + t2 * 9.0 * d_[3])));
  }
  return theta * poly;
}

Eigen::Vector2d LensModel::distort(const Eigen::Vector2d& p, Eigen::Matrix2d* jacobian) const {
  switch (kind_) {
    case LensKind::kPinhole:
      if (jacobian) {
        jacobian->setIdentity();
      }
      return p;
    case LensKind::kFisheye: {
      const double r = p.norm();
      if (r < 1e-12) {
        if (jacobian) {
          jacobian->setIdentity();
        }
        return p;
      }
      const double theta = std::atan(r);
      double dtd = 0.0;
      const double td = fisheye_theta_d(theta, &dtd);
      const double s = td / r;
      if (jacobian) {
        const double ds_dr = (dtd / (1.0 + r * r) * r - td) / (r * r);
        *jacobian = s * Eigen::Matrix2d::Identity() + (ds_dr / r) * (p * p.transpose());
      }
      return s * p;
    }
    case LensKind::kRadialTangential: {
      const double a = p.x(), b = p.y();
      const double k1 = d_[0], k2 = d_[1], p1 = d_[2], p2 = d_[3], k3 = d_[4];
      const double r2 = a * a + b * b;
      const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
      if (jacobian) {
        const double dr = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
        (*jacobian)(0, 0) = radial + 2.0 * a * a * dr + 2.0 * p1 * b + 6.0 * p2 * a;
        (*jacobian)(0, 1) = 2.0 * a * b * dr + 2.0 * p1 * a + 2.0 * p2 * b;
        (*jacobian)(1, 0) = 2.0 * a * b * dr + 2.0 * p1 * a + 2.0 * p2 * b;
        (*jacobian)(1, 1) = radial + 2.0 * b * b * dr + 6.0 * p1 * b + 2.0 * p2 * a;
      }
      return {a * radial + 2.0 * p1 * a * b + p2 * (r2 + 2.0 * a * a),
              b * radial + p1 * (r2 + 2.0 * b * b) + 2.0 * p2 * a * b};
    }
  }
  return p;
}

std::optional<Eigen::Vector2d> LensModel::project(const Eigen::Vector3d& ray) const {
  if (!ray.allFinite()) {
    return std::nullopt;
  }
  if (kind_ == LensKind::kFisheye) {
    const double r = std::hypot(ray.x(), ray.y());
    if (r == 0.0) {
      if (ray.z() > 0.0) {
        return to_pixel(Eigen::Vector2d::Zero());
      }
      return std::nullopt;
    }
    const double theta = std::atan2(r, ray.z());
    if (theta > valid_radius_) {
      return std::nullopt;
    }
    const double s = fisheye_theta_d(theta) / r;
    return to_pixel({s * ray.x(), s * ray.y()});
  }
  if (!(ray.z() > 0.0)) {
    return std::nullopt;
  }
  const Eigen::Vector2d p(ray.x() / ray.z(), ray.y() / ray.z());
  if (kind_ == LensKind::kRadialTangential && p.norm() > valid_radius_) {
    return std::nullopt;
  }
  return to_pixel(distort(p));
}

Unprojection LensModel::unproject(const Eigen::Vector2d& pixel,
                                  const LensInverseOptions& options) const {
  Unprojection u;
  const Eigen::Vector2d d((pixel.x() - k_.cx) / k_.fx, (pixel.y() - k_.cy) / k_.fy);
  if (!d.allFinite()) {
    return u;
  }
  const double f = std::max(k_.fx, k_.fy);
  if (kind_ == LensKind::kPinhole) {
    u.ray = Eigen::Vector3d(d.x(), d.y(), 1.0).normalized();
    u.converged = true;
    return u;
  }
  if (kind_ == LensKind::kFisheye) {
    const double td = d.norm();
    if (td < 1e-15) {
      u.ray = Eigen::Vector3d(d.x(), d.y(), 1.0).normalized();
      u.converged = true;
      return u;
    }
    // Newton on theta_d(theta) = td, kept inside [0, valid_radius] where theta_d increases.
    double theta = std::min(td, valid_radius_);
    for (int it = 0; it < options.max_iterations; ++it) {
      double dtd = 0.0;
      const double e = fisheye_theta_d(theta, &dtd) - td;
      u.residual_px = std::abs(e) * f;
      if (u.residual_px < options.tolerance_px) {
        u.converged = true;
        break;
      }
      u.iterations = it + 1;
      theta = std::clamp(theta - e / dtd, 0.0, valid_radius_);
    }
    if (!u.converged) {
      u.residual_px = std::abs(fisheye_theta_d(theta) - td) * f;
      u.converged = u.residual_px < options.tolerance_px;
    }
    const double s = std::sin(theta) / td;
    u.ray = Eigen::Vector3d(s * d.x(), s * d.y(), std::cos(theta));
    return u;
  }
  // Radial-tangential: 2-D Newton on distort(p) = d with the analytic Jacobian, step halving
  // when a step does not reduce the residual.
  Eigen::Vector2d p = d;
  Eigen::Matrix2d j;
  Eigen::Vector2d e = distort(p, &j) - d;
  auto pixels = [&](const Eigen::Vector2d& v) { return std::hypot(v.x() * k_.fx, v.y() * k_.fy); };
  u.residual_px = pixels(e);
  for (int it = 0; it < options.max_iterations && u.residual_px >= options.tolerance_px; ++it) {
    u.iterations = it + 1;
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-300)) {
      break;
    }
    const Eigen::Vector2d step = j.inverse() * e;
    double scale = 1.0;
    bool improved = false;
    for (int h = 0; h < 30; ++h, scale *= 0.5) {
      const Eigen::Vector2d candidate = p - scale * step;
      Eigen::Matrix2d jc;
      const Eigen::Vector2d ec = distort(candidate, &jc) - d;
      if (pixels(ec) < u.residual_px) {
        p = candidate;
        e = ec;
        j = jc;
        u.residual_px = pixels(ec);
        improved = true;
        break;
      }
    }
    if (!improved) {
      break;
    }
  }
  u.converged = u.residual_px < options.tolerance_px && p.norm() <= valid_radius_;
  u.ray = Eigen::Vector3d(p.x(), p.y(), 1.0).normalized();
  return u;
}

std::string LensModel::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s %dx%d f %.3f,%.3f c %.3f,%.3f d %.6g %.6g %.6g %.6g %.6g",
                to_string(kind_), k_.width, k_.height, k_.fx, k_.fy, k_.cx, k_.cy, d_[0], d_[1],
                d_[2], d_[3], d_[4]);
  return buf;
}

}  // namespace dvs::core
