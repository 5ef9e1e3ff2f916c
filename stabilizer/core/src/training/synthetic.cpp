#include "dvs/core/training/synthetic.hpp"

#include <cmath>

#include "dvs/core/losses/quat4.hpp"
#include "dvs/engine/nn/init.hpp"

namespace dvs::core::training {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

TrainSequence synthetic_sequence(const SyntheticOptions& o) {
  engine::nn::Rng rng(o.seed);
  double freq[3][3], phase[3][3];
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) {
      freq[a][k] = rng.uniform(0.5f, 8.0f);
      phase[a][k] = rng.uniform(0.0f, static_cast<float>(2 * kPi));
    }
  }
  const double amp = o.shake_deg * kPi / 180.0;
  std::vector<GyroSample> gyro;
  const long n = static_cast<long>(o.seconds * o.gyro_hz);
  for (long i = 0; i <= n; ++i) {
    const double t = i / o.gyro_hz;
    GyroSample g;
    g.t_ns = static_cast<TimeNs>(std::llround(t * 1e9));
    for (int a = 0; a < 3; ++a) {
      double w = 0.0;
      for (int k = 0; k < 3; ++k) {
        // d/dt of amp·sin(2πft + φ)/3: the angle stays within the amplitude.
        w += amp / 3.0 * 2 * kPi * freq[a][k] * std::cos(2 * kPi * freq[a][k] * t + phase[a][k]);
      }
      g.omega[a] = w;
    }
    g.omega[1] += o.pan_deg_s * kPi / 180.0;
    gyro.push_back(g);
  }
  TrainSequence seq;
  seq.name = "synthetic-" + std::to_string(o.seed);
  seq.real = OrientationTrack::from_gyro(gyro);
  seq.camera = losses::LossCamera::from(o.camera);
  seq.frame_times = uniform_frame_times(seq.real.front_time(), seq.real.back_time(), o.fps, 0);
  if (o.flow_w > 0 && o.flow_h > 0) {
    seq.flow_w = o.flow_w;
    seq.flow_h = o.flow_h;
    seq.flows.resize(seq.frame_times.size());
    const losses::LossCamera& cam = seq.camera;
    auto move = [&](const losses::M3& M, double nx, double ny, double* mx, double* my) {
      const double y[3] = {(nx * cam.width - cam.cx) / cam.fx, (ny * cam.height - cam.cy) / cam.fy,
                           1.0};
      double m[3];
      for (int i = 0; i < 3; ++i) {
        m[i] = M[3 * i] * y[0] + M[3 * i + 1] * y[1] + M[3 * i + 2] * y[2];
      }
      *mx = (cam.fx * m[0] / m[2] + cam.cx) / cam.width;
      *my = (cam.fy * m[1] / m[2] + cam.cy) / cam.height;
    };
    const std::size_t plane = static_cast<std::size_t>(o.flow_w) * o.flow_h;
    for (std::size_t k = 1; k < seq.frame_times.size(); ++k) {
      const Quat a = seq.real.at(seq.frame_times[k - 1]).q;
      const Quat b = seq.real.at(seq.frame_times[k]).q;
      const losses::Q4 qa{a.x, a.y, a.z, a.w}, qb{b.x, b.y, b.z, b.w};
      // Camera k−1 → k: X_k = R(b)R(a)ᵀ X_{k−1}.
      const losses::M3 fwd =
          losses::matmul(losses::rotation(qb), losses::transpose(losses::rotation(qa)));
      const losses::M3 bwd = losses::transpose(fwd);
      std::vector<float>& f = seq.flows[k];
      f.assign(4 * plane, 0.0f);
      for (int yy = 0; yy < o.flow_h; ++yy) {
        for (int xx = 0; xx < o.flow_w; ++xx) {
          const double nx = (xx + 0.5) / o.flow_w, ny = (yy + 0.5) / o.flow_h;
          const std::size_t i = static_cast<std::size_t>(yy) * o.flow_w + xx;
          double mx = 0.0, my = 0.0;
          move(fwd, nx, ny, &mx, &my);
          f[i] = static_cast<float>(mx - nx);
          f[plane + i] = static_cast<float>(my - ny);
          move(bwd, nx, ny, &mx, &my);
          f[2 * plane + i] = static_cast<float>(mx - nx);
          f[3 * plane + i] = static_cast<float>(my - ny);
        }
      }
    }
  }
  return seq;
}

}  // namespace dvs::core::training
