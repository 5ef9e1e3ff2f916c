// Per-stage cost of the video layer at 1080p: dense map from a 12x12 mesh, remap with the float
// map vs OpenCV's fixed-point map (including its conversion), DIS flow at 480x270.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "dvs/video/mesh_render.hpp"
#include "dvs/video/optical_flow.hpp"

namespace {

cv::Mat frame(cv::Size size, unsigned seed) {
  cv::Mat noise(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat out;
  cv::GaussianBlur(noise, out, {0, 0}, 2.0);
  return out;
}

const cv::Size k1080(1920, 1080);

dvs::video::WarpGrid mild_grid() {
  const double a = 0.01;
  const cv::Matx33d h(std::cos(a) * 1.05, -std::sin(a), 12.0, std::sin(a), std::cos(a) * 1.05, -8.0,
                      1e-6, 0.0, 1.0);
  return dvs::video::homography_grid(h, 12, 12, k1080);
}

void BM_BuildMapFloat(benchmark::State& state) {
  dvs::video::RenderOptions o;
  o.fixed_point_map = false;
  dvs::video::MeshRenderer r(k1080, o);
  const auto g = mild_grid();
  for (auto _ : state) {
    r.build_map(g);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_BuildMapFloat)->Unit(benchmark::kMillisecond);

void BM_RenderFrame(benchmark::State& state) {
  dvs::video::RenderOptions o;
  o.fixed_point_map = state.range(0) != 0;
  dvs::video::MeshRenderer r(k1080, o);
  const auto g = mild_grid();
  const cv::Mat in = frame(k1080, 1);
  cv::Mat out;
  for (auto _ : state) {
    r.render(g, in, out);
    benchmark::ClobberMemory();
  }
  state.SetLabel(o.fixed_point_map ? "map + convertMaps(16SC2) + remap" : "float map + remap");
}
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_DisFlowPair(benchmark::State& state) {
  const auto preset = static_cast<dvs::video::FlowPreset>(state.range(0));
  dvs::video::FlowEstimator est({480, 270}, preset);
  const cv::Mat a = frame({480, 270}, 2);
  cv::Mat b;
  cv::warpAffine(a, b, cv::Matx23d(1, 0, 2.5, 0, 1, -1.5), a.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT_101);
  for (auto _ : state) {
    auto f = est.compute(a, b);
    benchmark::DoNotOptimize(f.forward.data);
  }
  state.SetLabel("forward + backward");
}
BENCHMARK(BM_DisFlowPair)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
