#include "dvs/core/smoothing/crop_limit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dvs/core/smoothing/pose_path.hpp"

namespace dvs::core::smoothing {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Whether the crop window (pinhole zoom·f, centred on the principal point) of a virtual camera
// turned by `turn` from the real one lies inside the real frame. A pinhole maps the window's edges
// to straight segments and the frame is convex, so the four corners decide.
bool crop_window_inside(const Eigen::Matrix3d& turn, const Intrinsics& k, double zoom) {
  for (int c = 0; c < 4; ++c) {
    const double u = (c & 1) != 0 ? k.width : 0.0;
    const double v = (c & 2) != 0 ? k.height : 0.0;
    const Eigen::Vector3d ray =
        turn * Eigen::Vector3d((u - k.cx) / (zoom * k.fx), (v - k.cy) / (zoom * k.fy), 1.0);
    if (ray.z() <= 0.0) {
      return false;
    }
    const double x = k.fx * ray.x() / ray.z() + k.cx;
    const double y = k.fy * ray.y() / ray.z() + k.cy;
    if (x < 0.0 || x > k.width || y < 0.0 || y > k.height) {
      return false;
    }
  }
  return true;
}

}  // namespace

double pinhole_crop_margin(const Intrinsics& k, double zoom) {
  if (zoom <= 1.0) {
    return 0.0;
  }
  // The least over axes of the largest turn that keeps the window inside. It is not at pure pitch
  // or yaw: a little roll with them swings the window's corners out sooner. So: a 15-degree grid
  // of axes over the sphere, then a local search around its three best with halving steps down to
  // 0.001 degrees.
  // tests/core/online/crop_margin_test.cpp holds the result against random axes.
  const auto axis_at = [](double elevation, double azimuth) {
    return Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  };
  const auto largest_turn = [&](double elevation, double azimuth) {
    const Eigen::Vector3d axis = axis_at(elevation, azimuth);
    double lo = 0.0, hi = 0.5 * kPi;  // lo keeps the window inside, hi does not
    while (hi - lo > 1e-11) {
      const double mid = 0.5 * (lo + hi);
      const bool inside =
          crop_window_inside(Eigen::AngleAxisd(mid, axis).toRotationMatrix(), k, zoom);
      (inside ? lo : hi) = mid;
    }
    return lo;
  };
  struct Candidate {
    double turn, elevation, azimuth;
  };
  std::vector<Candidate> grid;
  constexpr int kSteps = 12;  // 15 degrees
  for (int e = -kSteps / 2; e <= kSteps / 2; ++e) {
    for (int a = 0; a < 2 * kSteps; ++a) {
      const double elevation = kPi * e / kSteps, azimuth = kPi * a / kSteps;
      grid.push_back({largest_turn(elevation, azimuth), elevation, azimuth});
    }
  }
  std::partial_sort(grid.begin(), grid.begin() + 3, grid.end(),
                    [](const Candidate& x, const Candidate& y) { return x.turn < y.turn; });
  double margin = grid.front().turn;
  for (int i = 0; i < 3; ++i) {
    Candidate c = grid[static_cast<std::size_t>(i)];
    for (double step = kPi / kSteps / 2; step > 1e-5 * kPi / 180; step *= 0.5) {
      bool moved = true;
      while (moved) {
        moved = false;
        for (const auto& [de, da] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const double elevation = c.elevation + de * step, azimuth = c.azimuth + da * step;
          const double turn = largest_turn(elevation, azimuth);
          if (turn < c.turn) {
            c = {turn, elevation, azimuth};
            moved = true;
          }
        }
      }
    }
    margin = std::min(margin, c.turn);
  }
  return margin;
}

CropLimit CropLimit::cone(double max_rad) {
  CropLimit c;
  if (max_rad > 0.0) {
    c.kind_ = Kind::kCone;
    c.least_rad_ = max_rad;
  }
  return c;
}

CropLimit CropLimit::pinhole_window(const Intrinsics& camera, double zoom) {
  CropLimit c;
  if (zoom > 1.0) {
    if (!(camera.fx > 0.0 && camera.fy > 0.0 && camera.width > 0 && camera.height > 0)) {
      throw std::invalid_argument("crop limit: the camera needs a positive focal length and size");
    }
    c.kind_ = Kind::kPinhole;
    c.camera_ = camera;
    c.zoom_ = zoom;
    c.least_rad_ = pinhole_crop_margin(camera, zoom);
  }
  return c;
}

bool CropLimit::fits_turn(const Eigen::Vector3d& d) const {
  switch (kind_) {
    case Kind::kNone:
      return true;
    case Kind::kCone:
      return d.norm() <= least_rad_;
    case Kind::kPinhole:
      if (d.norm() <= least_rad_) {
        return true;  // within the least room of every axis
      }
      // A ray of the virtual camera, in the real camera: R(real)·R(virt)ᵀ, with
      // virt = exp(d)·real this is R(exp(d))ᵀ.
      return crop_window_inside(to_rotation_matrix(rotation_exp(d)).transpose(), camera_, zoom_);
  }
  return true;
}

bool CropLimit::fits(const Quat& virt, const Quat& real, double fraction) const {
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("crop limit: the fraction of the room must be in (0, 1]");
  }
  // The turn from the real camera to the virtual one, shortest arc.
  return fits_turn(rotation_log(virt * conjugate(real)) / fraction);
}

Quat CropLimit::limit(const Quat& virt, const Quat& real) const {
  if (kind_ == Kind::kNone) {
    return virt;
  }
  const Eigen::Vector3d d = rotation_log(virt * conjugate(real));
  if (fits_turn(d)) {
    return virt;
  }
  if (kind_ == Kind::kCone) {
    return normalized(rotation_exp(d * (least_rad_ / d.norm())) * real);
  }
  // Along the turn's own axis: the largest scale that fits, at least the least room's.
  double lo = least_rad_ / d.norm(), hi = 1.0;  // lo fits, hi does not
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (fits_turn(d * mid) ? lo : hi) = mid;
  }
  return normalized(rotation_exp(d * lo) * real);
}

}  // namespace dvs::core::smoothing
