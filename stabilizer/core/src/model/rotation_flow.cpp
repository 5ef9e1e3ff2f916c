#include "dvs/core/model/rotation_flow.hpp"

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "dvs/core/quaternion.hpp"

namespace dvs::core::model {
namespace {

// Fixed-point steps on the target row's time. Each step shrinks the row's error by about
// f·ω·readout/H (0.05 at 86 °/s, f 500 px, 25 ms over 360 rows), so a few steps reach the
// tolerance; the cap only guards against rates where the map stops contracting.
constexpr int kMaxRowSteps = 8;
constexpr double kRowTolerancePx = 1e-4;

TimeNs row_time(TimeNs centre, TimeNs readout, double y, double height) {
  return centre + static_cast<TimeNs>(static_cast<double>(readout) * (y / height - 0.5));
}

void check(const FlowPairGeometry& pair, int w, int h, std::size_t size, const char* who) {
  const Intrinsics& k = pair.camera;
  if (w <= 0 || h <= 0 || k.width <= 0 || k.height <= 0 || !(k.fx > 0.0) || !(k.fy > 0.0)) {
    throw std::invalid_argument(
        std::string(who) + ": needs a positive grid and a camera with positive size and focal");
  }
  if (size != static_cast<std::size_t>(4) * static_cast<std::size_t>(w) * h) {
    throw std::invalid_argument(std::string(who) + ": the buffer holds " + std::to_string(size) +
                                " floats, a " + std::to_string(w) + "x" + std::to_string(h) +
                                " flow input has " + std::to_string(4 * w * h));
  }
}

// One direction: points of frame a (centre ta) into frame b (centre tb); writes u, v planes.
void one_way(const PoseSource& poses, TimeNs ta, TimeNs tb, const FlowPairGeometry& pair, int w,
             int h, float* u, float* v) {
  const Intrinsics& k = pair.camera;
  const double W = k.width, H = k.height;
  for (int y = 0; y < h; ++y) {
    const double py = (y + 0.5) * H / h;
    const Eigen::Matrix3d Ra_t =
        to_rotation_matrix(poses.at(row_time(ta, pair.readout_ns, py, H)).q).transpose();
    for (int x = 0; x < w; ++x) {
      const double px = (x + 0.5) * W / w;
      const Eigen::Vector3d d = Ra_t * Eigen::Vector3d((px - k.cx) / k.fx, (py - k.cy) / k.fy, 1.0);
      double qx = px, qy = py;
      bool ok = true;
      for (int s = 0; s < kMaxRowSteps && ok; ++s) {
        const Eigen::Vector3d c =
            to_rotation_matrix(poses.at(row_time(tb, pair.readout_ns, qy, H)).q) * d;
        ok = c.z() > 1e-9;
        if (ok) {
          const double row = qy;
          qx = k.fx * c.x() / c.z() + k.cx;
          qy = k.fy * c.y() / c.z() + k.cy;
          if (std::abs(qy - row) < kRowTolerancePx || pair.readout_ns == 0) {
            break;
          }
        }
      }
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      u[i] = ok ? static_cast<float>((qx - px) / W) : 0.0f;
      v[i] = ok ? static_cast<float>((qy - py) / H) : 0.0f;
    }
  }
}

}  // namespace

const char* to_string(FlowInputKind kind) {
  return kind == FlowInputKind::kResidual ? "residual" : "raw";
}

FlowInputKind flow_input_kind_from_string(const std::string& text) {
  if (text == "raw") {
    return FlowInputKind::kRaw;
  }
  if (text == "residual") {
    return FlowInputKind::kResidual;
  }
  throw std::invalid_argument("flow input must be 'raw' or 'residual', got '" + text + "'");
}

void rotation_flow(const PoseSource& poses, const FlowPairGeometry& pair, int w, int h,
                   std::span<float> out) {
  check(pair, w, h, out.size(), "rotation_flow");
  const std::size_t plane = static_cast<std::size_t>(w) * h;
  float* o = out.data();
  one_way(poses, pair.prev_centre_ns, pair.centre_ns, pair, w, h, o, o + plane);
  one_way(poses, pair.centre_ns, pair.prev_centre_ns, pair, w, h, o + 2 * plane, o + 3 * plane);
}

void subtract_rotation_flow(const PoseSource& poses, const FlowPairGeometry& pair, int w, int h,
                            std::span<float> flow) {
  check(pair, w, h, flow.size(), "subtract_rotation_flow");
  std::vector<float> predicted(flow.size());
  rotation_flow(poses, pair, w, h, predicted);
  for (std::size_t i = 0; i < flow.size(); ++i) {
    flow[i] -= predicted[i];
  }
}

}  // namespace dvs::core::model
