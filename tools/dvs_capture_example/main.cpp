// How a capture pipeline drives dvs::core::online::OnlineStabilizer: sensor samples and frame
// timings are handed over as they "arrive" (here replayed from a log in time order: a gyro or
// OIS sample at its timestamp, a frame when its readout ends), and each frame's virtual pose and
// warp mesh are taken out as soon as the stabilizer releases them (after ~400 ms of look-ahead).
// A real camera app would render the frame it kept in its own queue with that mesh.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/plain_csv.hpp"
#include "dvs/tools/cli.hpp"

namespace {

constexpr const char* kHelp =
    R"(usage: dvs_capture_example SENSORS.csv [--weights FILE] [--fixed-point]

Replays a dvs plain sensor log (dvs-sensors,1, e.g. tests/data/phone-sample/sample.sensors.csv)
into the online stabilizer in arrival order and prints, per frame: index, centre time, when it
was released (the gyro time at release, i.e. the latency), the real and virtual quaternions and
the mesh's centre vertex. --weights runs the learned model sensor-only; otherwise the
exponential (EIS) baseline.

  --weights FILE        a dvs_train weight file (sensor-only use)
  --fixed-point         the integer Q2.30 / Q20.12 rotation pipeline (default: double)
)";

void print_quat(const dvs::core::Quat& q) {
  std::printf(" %+.6f %+.6f %+.6f %+.6f", q.x, q.y, q.z, q.w);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path, weights;
  bool fixed = false;
  CLI::App app;
  dvs::tools::configure(app, "dvs_capture_example", kHelp);
  app.add_option("SENSORS.csv", path);
  app.add_option("--weights", weights);
  app.add_flag("--fixed-point", fixed);
  if (const auto status = dvs::tools::parse(app, argc, argv, [&] {
        if (path.empty())
          throw dvs::tools::UsageError("no SENSORS.csv given");
      }))
    return *status;
  return dvs::tools::run_tool("dvs_capture_example", [&] {
    const dvs::core::SensorLog log = dvs::core::read_plain_csv(path);
    if (!log.intrinsics)
      throw std::runtime_error(path + ": no intrinsics record");
    dvs::core::online::OnlineOptions o;
    o.intrinsics = *log.intrinsics;
    o.pipeline = fixed ? dvs::core::online::RotationPipeline::kFixed
                       : dvs::core::online::RotationPipeline::kFloat;
    std::unique_ptr<dvs::core::online::VirtualPosePredictor> predictor;
    if (!weights.empty()) {
      predictor = dvs::core::online::LearnedPredictor::load(weights, /*sensor_only=*/true);
    } else {
      predictor = std::make_unique<dvs::core::online::ExponentialPredictor>();
    }
    dvs::core::online::OnlineStabilizer stab(o, std::move(predictor));
    const std::size_t centre =
        static_cast<std::size_t>(o.mesh.rows / 2) * static_cast<std::size_t>(o.mesh.cols) +
        static_cast<std::size_t>(o.mesh.cols / 2);
    std::printf(
        "# frame centre_ns released_at_gyro_ns real(x y z w) virtual(x y z w) "
        "mesh_centre(x y)\n");
    auto take_ready = [&] {
      while (auto r = stab.pop()) {
        std::printf("%lld %lld %lld", static_cast<long long>(r->index),
                    static_cast<long long>(r->timing.centre_ns()),
                    static_cast<long long>(stab.gyro_until().value_or(0)));
        print_quat(r->real_pose);
        print_quat(r->virtual_pose);
        std::printf(" %.2f %.2f%s\n", r->inverse_mesh[centre].x, r->inverse_mesh[centre].y,
                    r->look_ahead_complete ? "" : " (end of stream)");
      }
    };
    // Merge the three streams by arrival time.
    std::size_t g = 0, s = 0, f = 0;
    auto frame_arrival = [&](std::size_t k) {
      return log.frames[k].t_start_ns + log.frames[k].readout_ns;
    };
    while (g < log.gyro.size() || s < log.ois.size() || f < log.frames.size()) {
      const auto tg = g < log.gyro.size() ? log.gyro[g].t_ns : INT64_MAX;
      const auto ts = s < log.ois.size() ? log.ois[s].t_ns : INT64_MAX;
      const auto tf = f < log.frames.size() ? frame_arrival(f) : INT64_MAX;
      if (tf <= tg && tf <= ts) {
        stab.push_frame(log.frames[f++]);
      } else if (tg <= ts) {
        stab.push_gyro(log.gyro[g++]);
      } else {
        stab.push_ois(log.ois[s++]);
      }
      take_ready();
    }
    stab.finish();
    take_ready();
    return 0;
  });
}
