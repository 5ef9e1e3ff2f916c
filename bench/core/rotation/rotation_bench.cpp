// Per-stage costs of the rotation pipeline, double and fixed point: integration per gyro sample,
// orientation lookup, pose-history features per frame, warp mesh per frame.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "dvs/core/fixed/fixed_convert.hpp"
#include "dvs/core/fixed/fixed_gyro_integration.hpp"
#include "dvs/core/fixed/fixed_mesh.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/motion/gyro_integration.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/motion/pose_history.hpp"
#include "dvs/core/motion/pose_queue.hpp"
#include "dvs/core/sensors/reference_camera.hpp"

namespace dvs::core {
namespace {

constexpr TimeNs kDt = 1'000'000;  // 1 kHz
constexpr int kSamples = 20'000;   // 20 s

std::vector<GyroSample> gyro_log() {
  std::vector<GyroSample> s(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double t = i * 1e-3;
    s[static_cast<std::size_t>(i)] = {
        i * kDt, {3 * std::sin(2.1 * t), 5 * std::cos(1.3 * t), 2 * std::sin(7.7 * t + 1)}};
  }
  return s;
}

const std::vector<GyroSample>& gyro() {
  static const std::vector<GyroSample> g = gyro_log();
  return g;
}

std::vector<fx::GyroSampleQ> gyro_fixed() {
  std::vector<fx::GyroSampleQ> q;
  for (const auto& s : gyro()) {
    q.push_back(fx::to_fixed(s));
  }
  return q;
}

void BM_IntegrateDouble(benchmark::State& state) {
  const auto& g = gyro();
  for (auto _ : state) {
    GyroIntegrator integrator;
    for (const auto& s : g) {
      benchmark::DoNotOptimize(integrator.push(s));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kSamples);
}
BENCHMARK(BM_IntegrateDouble)->Unit(benchmark::kMicrosecond);

void BM_IntegrateFixed(benchmark::State& state) {
  const auto g = gyro_fixed();
  for (auto _ : state) {
    fx::FixedGyroIntegrator integrator;
    for (const auto& s : g) {
      benchmark::DoNotOptimize(integrator.push(s));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kSamples);
}
BENCHMARK(BM_IntegrateFixed)->Unit(benchmark::kMicrosecond);

std::vector<TimeNs> probe_times() {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<TimeNs> t(0, (kSamples - 1) * kDt);
  std::vector<TimeNs> p(1024);
  for (auto& v : p) {
    v = t(rng);
  }
  return p;
}

void BM_LookupDouble(benchmark::State& state) {
  const auto method =
      state.range(0) == 0 ? InterpolationMethod::kSlerp : InterpolationMethod::kNlerp;
  const auto track = OrientationTrack::from_gyro(gyro(), method);
  const auto probes = probe_times();
  for (auto _ : state) {
    for (TimeNs t : probes) {
      benchmark::DoNotOptimize(track.at(t));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1024);
  state.SetLabel(state.range(0) == 0 ? "slerp" : "nlerp");
}
BENCHMARK(BM_LookupDouble)->Arg(0)->Arg(1);

void BM_LookupFixed(benchmark::State& state) {
  const auto g = gyro_fixed();
  std::vector<fx::TimedQuatQ30> poses(g.size());
  fx::integrate_gyro_fixed(g, poses);
  const auto probes = probe_times();
  for (auto _ : state) {
    for (TimeNs t : probes) {
      benchmark::DoNotOptimize(fx::orientation_at_fixed(poses, t));
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1024);
}
BENCHMARK(BM_LookupFixed);

// One frame's network pose input (84 + 8 floats) from the bounded online queues.
void BM_HistoryPerFrame(benchmark::State& state) {
  GyroPoseQueue real(1024);
  const auto& g = gyro();
  for (int i = 0; i < 1000; ++i) {
    real.append(g[static_cast<std::size_t>(i)]);
  }
  PoseQueue virt(32);
  for (TimeNs t = 100'000'000; t < 500'000'000; t += 33'333'333) {
    virt.push({t, real.at(t).q});
  }
  const HistoryParams params;
  std::vector<float> out_real(params.real_floats()), out_virtual(params.virtual_floats());
  const TimeNs centre = 500'000'000;
  for (auto _ : state) {
    benchmark::DoNotOptimize(real_history_features(real, centre, params, out_real));
    benchmark::DoNotOptimize(virtual_history_features(virt, real, centre, params, out_virtual));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_HistoryPerFrame);

const Intrinsics kHd = kReferenceCamera;

std::vector<RowPose> row_poses() {
  const auto track = OrientationTrack::from_gyro(gyro());
  std::vector<RowPose> p(12);
  sample_row_poses(track, std::span<const OisSample>{}, FrameTiming{1'000'000'000, 0, 30'000'000},
                   p);
  return p;
}

void BM_MeshDouble(benchmark::State& state) {
  RollingShutterWarp warp(kHd);
  const auto poses = row_poses();
  warp.set_frame(poses, poses[6].q);
  std::vector<MeshPoint> out(warp.vertex_count());
  const bool inverse = state.range(0) == 1;
  for (auto _ : state) {
    if (inverse) {
      benchmark::DoNotOptimize(warp.inverse_mesh(out));
    } else {
      warp.forward_mesh(out);
    }
    benchmark::ClobberMemory();
  }
  state.SetLabel(inverse ? "inverse 12x12" : "forward 12x12");
}
BENCHMARK(BM_MeshDouble)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_MeshFixed(benchmark::State& state) {
  std::vector<fx::FixedRowPose> poses;
  for (const RowPose& p : row_poses()) {
    poses.push_back(fx::to_fixed(p));
  }
  const fx::FixedIntrinsics k = fx::to_fixed(kHd);
  const fx::FixedMeshParams params;
  std::vector<fx::PointQ12> out(144);
  const bool inverse = state.range(0) == 1;
  for (auto _ : state) {
    if (inverse) {
      benchmark::DoNotOptimize(fx::fixed_inverse_mesh(k, params, poses, poses[6].q, out));
    } else {
      benchmark::DoNotOptimize(fx::fixed_forward_mesh(k, params, poses, poses[6].q, out));
    }
    benchmark::ClobberMemory();
  }
  state.SetLabel(inverse ? "inverse 12x12" : "forward 12x12");
}
BENCHMARK(BM_MeshFixed)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The inverse mesh through an action-camera fisheye (output undistorted), double and integer.
LensModel hd_fisheye() {
  return LensModel::fisheye(kHd, {0.052, -0.031, 0.012, -0.0021});
}

void BM_MeshLensDouble(benchmark::State& state) {
  RollingShutterWarp warp(hd_fisheye(), WarpMeshParams{}, LensOutput::kPinhole);
  const auto poses = row_poses();
  warp.set_frame(poses, poses[6].q);
  std::vector<MeshPoint> out(warp.vertex_count());
  for (auto _ : state) {
    benchmark::DoNotOptimize(warp.inverse_mesh(out));
    benchmark::ClobberMemory();
  }
  state.SetLabel("fisheye inverse 12x12");
}
BENCHMARK(BM_MeshLensDouble)->Unit(benchmark::kMicrosecond);

void BM_MeshLensFixed(benchmark::State& state) {
  std::vector<fx::FixedRowPose> poses;
  for (const RowPose& p : row_poses()) {
    poses.push_back(fx::to_fixed(p));
  }
  const fx::FixedLensSetup lens = fx::to_fixed(hd_fisheye(), LensOutput::kPinhole);
  const fx::FixedIntrinsics k = fx::to_fixed(kHd);
  const fx::FixedMeshParams params;
  std::vector<fx::PointQ12> out(144);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fx::fixed_inverse_mesh(k, params, lens, poses, poses[6].q, out));
    benchmark::ClobberMemory();
  }
  state.SetLabel("fisheye inverse 12x12");
}
BENCHMARK(BM_MeshLensFixed)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dvs::core

BENCHMARK_MAIN();
