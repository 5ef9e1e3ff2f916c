// Embedding dvs's online stabilizer in a capture program (docs/embedding.md walks through it).
// A synthetic camera -- a slow pan with hand shake, a 1 kHz gyro, 30 fps rolling-shutter frames --
// stands in for the device: sensor samples and frame timings are pushed as they would arrive, and
// after every push the program takes out every frame the stabilizer has finished (pop() until it
// returns nothing). Each result carries the frame's virtual pose and the inverse warp mesh the
// renderer applies to that frame.
//
//   embed_online [WEIGHTS.dvsw]   the learned model (sensor-only); without it the EIS baseline
//
// Exit status 0 when every frame came out, in order, and the virtual camera moved more smoothly
// than the real one; 1 otherwise.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/quaternion.hpp"

namespace {

using dvs::core::Quat;
using dvs::core::TimeNs;

constexpr double kPi = 3.14159265358979323846;
constexpr TimeNs kMs = 1'000'000;

// Body rates in rad/s, camera frame (x right, y down, z forward): a 0.2 rad/s pan plus shake.
Eigen::Vector3d shaky_rates(double t) {
  return {0.08 * std::sin(2 * kPi * 5.3 * t) + 0.03 * std::sin(2 * kPi * 11.0 * t),
          0.2 + 0.10 * std::sin(2 * kPi * 4.1 * t + 1.0), 0.05 * std::sin(2 * kPi * 7.7 * t + 2.0)};
}

// Sum of the rotation's second differences: how jerky a sequence of orientations is.
double jerk(const std::vector<Quat>& q) {
  double sum = 0.0;
  for (std::size_t k = 2; k < q.size(); ++k) {
    const Quat step1 = q[k - 1] * dvs::core::conjugate(q[k - 2]);
    const Quat step2 = q[k] * dvs::core::conjugate(q[k - 1]);
    sum += dvs::core::angle_between(step2, step1);
  }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // 1. Options: the intrinsics of the frames the mesh is for, the mesh and crop, the pipeline.
    dvs::core::online::OnlineOptions options;
    options.intrinsics = {1500.0, 1500.0, 960.0, 540.0, 1920, 1080};
    options.mesh.zoom = 1.15;  // 15 % crop: the virtual camera may turn within that margin
    options.pipeline = dvs::core::online::RotationPipeline::kFloat;  // or kFixed (integer only)

    // 2. A predictor: the learned model (sensor-only needs no optical flow) or classic EIS.
    std::unique_ptr<dvs::core::online::VirtualPosePredictor> predictor;
    if (argc > 1) {
      predictor = dvs::core::online::LearnedPredictor::load(argv[1], /*sensor_only=*/true);
    } else {
      predictor = std::make_unique<dvs::core::online::ExponentialPredictor>();
    }
    dvs::core::online::OnlineStabilizer stab(options, std::move(predictor));

    // 3. Feed the streams in arrival order; take out what is ready after every push.
    std::vector<Quat> real, virt;
    std::int64_t expected_index = 0;
    bool in_order = true;
    auto take_ready = [&] {
      while (std::optional<dvs::core::online::FrameOutput> out = stab.pop()) {
        in_order = in_order && out->index == expected_index++;
        real.push_back(out->real_pose);
        virt.push_back(out->virtual_pose);
        // A renderer would now warp frame out->index with out->inverse_mesh
        // (options.mesh.rows x options.mesh.cols input-pixel positions, row-major).
      }
    };
    const TimeNs gyro_period = 1 * kMs, frame_period = 33'333'333, readout = 20 * kMs;
    const TimeNs duration = 4000 * kMs;
    long frames_pushed = 0;
    TimeNs next_frame_start = 0;
    for (TimeNs t = 0; t <= duration; t += gyro_period) {
      stab.push_gyro({t, shaky_rates(static_cast<double>(t) * 1e-9)});
      take_ready();
      // A frame "arrives" when its last row has been read out.
      while (next_frame_start + readout <= t && next_frame_start + readout <= duration - kMs) {
        stab.push_frame({next_frame_start, 10 * kMs, readout});
        ++frames_pushed;
        next_frame_start += frame_period;
        take_ready();
      }
    }
    // 4. End of stream: the frames still waiting for look-ahead come out with what there is.
    stab.finish();
    take_ready();

    const double jr = jerk(real), jv = jerk(virt);
    std::printf("%s: %zu of %ld frames out%s; jerk real %.4f rad, virtual %.4f rad\n",
                stab.predictor().name().c_str(), virt.size(), frames_pushed,
                in_order ? " in order" : " OUT OF ORDER", jr, jv);
    const bool ok = in_order && static_cast<long>(virt.size()) == frames_pushed &&
                    frames_pushed > 100 && jv < 0.8 * jr;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_online: %s\n", e.what());
    return 1;
  }
}
