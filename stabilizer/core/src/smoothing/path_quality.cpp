#include "dvs/core/smoothing/path_quality.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dvs::core::smoothing {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

void check_camera(const Intrinsics& k) {
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || k.width <= 0 || k.height <= 0) {
    throw std::invalid_argument("path quality: the camera needs a focal length and a frame size");
  }
}

// Gaussian low-pass of samples at times t (seconds), normalised over the samples present.
std::vector<Eigen::Vector3d> gaussian_lowpass(const std::vector<double>& t,
                                              const std::vector<Eigen::Vector3d>& x, double sigma) {
  std::vector<Eigen::Vector3d> out(x.size(), Eigen::Vector3d::Zero());
  const double reach = 3.0 * sigma;
  std::size_t lo = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    while (t[lo] < t[i] - reach) {
      ++lo;
    }
    double wsum = 0.0;
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (std::size_t j = lo; j < x.size() && t[j] <= t[i] + reach; ++j) {
      const double d = (t[j] - t[i]) / sigma;
      const double w = std::exp(-0.5 * d * d);
      acc += w * x[j];
      wsum += w;
    }
    out[i] = acc / wsum;
  }
  return out;
}

// Pixel of a camera-frame ray; false behind the camera.
bool project(const Eigen::Vector3d& ray, const Intrinsics& k, Eigen::Vector2d* px) {
  if (ray.z() <= 1e-9) {
    return false;
  }
  *px = {k.fx * ray.x() / ray.z() + k.cx, k.fy * ray.y() / ray.z() + k.cy};
  return true;
}

}  // namespace

PathJitter high_frequency_jitter(const PosePath& path, const Intrinsics& camera,
                                 const JitterOptions& options) {
  check_camera(camera);
  if (path.size() < 3) {
    throw std::invalid_argument("path quality: need at least 3 poses, got " +
                                std::to_string(path.size()));
  }
  if (!(options.lowpass_sigma_s > 0.0) || options.edge_s < 0.0) {
    throw std::invalid_argument("path quality: low-pass sigma must be > 0 and edge >= 0");
  }
  std::vector<double> t;
  std::vector<Eigen::Vector3d> w;
  for (std::size_t k = 1; k < path.size(); ++k) {
    t.push_back(0.5e-9 * static_cast<double>(path.t_ns[k] + path.t_ns[k - 1]));
    w.push_back(rotation_log(path.q[k] * conjugate(path.q[k - 1])));
  }
  const std::vector<Eigen::Vector3d> slow = gaussian_lowpass(t, w, options.lowpass_sigma_s);
  const Eigen::Vector3d points[5] = {
      {0.0, 0.0, 1.0},
      {(0.0 - camera.cx) / camera.fx, (0.0 - camera.cy) / camera.fy, 1.0},
      {(camera.width - camera.cx) / camera.fx, (0.0 - camera.cy) / camera.fy, 1.0},
      {(0.0 - camera.cx) / camera.fx, (camera.height - camera.cy) / camera.fy, 1.0},
      {(camera.width - camera.cx) / camera.fx, (camera.height - camera.cy) / camera.fy, 1.0}};
  PathJitter out;
  double sum_deg2 = 0.0, sum_roll2 = 0.0, sum_px2 = 0.0;
  long px_count = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (t[i] < t.front() + options.edge_s || t[i] > t.back() - options.edge_s) {
      continue;
    }
    const Eigen::Vector3d hf = w[i] - slow[i];
    sum_deg2 += hf.squaredNorm() * kDeg * kDeg;
    sum_roll2 += hf.z() * hf.z() * kDeg * kDeg;
    const Eigen::Matrix3d r = to_rotation_matrix(rotation_exp(hf));
    for (const Eigen::Vector3d& p : points) {
      Eigen::Vector2d a, b;
      if (project(p, camera, &a) && project(r * p, camera, &b)) {
        const double d = (b - a).norm();
        sum_px2 += d * d;
        out.max_px = std::max(out.max_px, d);
        ++px_count;
      }
    }
    ++out.frames;
  }
  if (out.frames == 0) {
    throw std::invalid_argument("path quality: the path is shorter than twice the edge time");
  }
  out.rms_deg = std::sqrt(sum_deg2 / static_cast<double>(out.frames));
  out.roll_rms_deg = std::sqrt(sum_roll2 / static_cast<double>(out.frames));
  out.rms_px = std::sqrt(sum_px2 / static_cast<double>(std::max<long>(1, px_count)));
  return out;
}

double frame_crop_needed(const Quat& real, const Quat& virt, const Intrinsics& camera,
                         double zoom_limit) {
  check_camera(camera);
  // Virtual camera -> world -> real camera.
  const Eigen::Matrix3d rel = to_rotation_matrix(real) * to_rotation_matrix(virt).transpose();
  constexpr int kPerEdge = 16;
  const auto contained = [&](double zoom) {
    for (int e = 0; e < 4; ++e) {
      for (int s = 0; s <= kPerEdge; ++s) {
        const double a = static_cast<double>(s) / kPerEdge;
        const double u = e < 2 ? a * camera.width : (e == 2 ? 0.0 : camera.width);
        const double v = e < 2 ? (e == 0 ? 0.0 : camera.height) : a * camera.height;
        const Eigen::Vector3d ray((u - camera.cx) / (zoom * camera.fx),
                                  (v - camera.cy) / (zoom * camera.fy), 1.0);
        Eigen::Vector2d px;
        if (!project(rel * ray, camera, &px) || px.x() < 0.0 || px.x() > camera.width ||
            px.y() < 0.0 || px.y() > camera.height) {
          return false;
        }
      }
    }
    return true;
  };
  if (contained(1.0)) {
    return 1.0;
  }
  if (!contained(zoom_limit)) {
    return zoom_limit;
  }
  double lo = 1.0, hi = zoom_limit;  // lo fails, hi holds
  while (hi - lo > 1e-5) {
    const double mid = 0.5 * (lo + hi);
    (contained(mid) ? hi : lo) = mid;
  }
  return hi;
}

CropNeed crop_needed(const std::vector<Quat>& real, const std::vector<Quat>& virt,
                     const Intrinsics& camera, double zoom_limit) {
  if (real.size() != virt.size() || real.empty()) {
    throw std::invalid_argument("crop_needed: need one real pose per virtual pose, got " +
                                std::to_string(real.size()) + " and " +
                                std::to_string(virt.size()));
  }
  std::vector<double> zooms;
  CropNeed out;
  for (std::size_t k = 0; k < real.size(); ++k) {
    zooms.push_back(frame_crop_needed(real[k], virt[k], camera, zoom_limit));
    out.max_deviation_deg = std::max(out.max_deviation_deg, angle_between(real[k], virt[k]) * kDeg);
  }
  out.max_zoom = *std::max_element(zooms.begin(), zooms.end());
  std::sort(zooms.begin(), zooms.end());
  out.p99_zoom = zooms[static_cast<std::size_t>(0.99 * static_cast<double>(zooms.size() - 1))];
  out.fov_kept = 1.0 / out.max_zoom;
  return out;
}

double step_residual_rms_deg(const std::vector<Quat>& path, const std::vector<Quat>& truth) {
  if (path.size() != truth.size() || path.size() < 2) {
    throw std::invalid_argument("step_residual_rms_deg: need two paths of equal length >= 2, got " +
                                std::to_string(path.size()) + " and " +
                                std::to_string(truth.size()));
  }
  double sum = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double a =
        angle_between(path[k] * conjugate(path[k - 1]), truth[k] * conjugate(truth[k - 1])) * kDeg;
    sum += a * a;
  }
  return std::sqrt(sum / static_cast<double>(path.size() - 1));
}

}  // namespace dvs::core::smoothing
