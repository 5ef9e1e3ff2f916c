// Per-stage cost of the video layer at 1080p, on one thread: dense map from a 12x12 mesh, remap
// with the float map vs OpenCV's fixed-point map (including its conversion), dvs's plane warp at
// each SIMD level, a whole 4:2:0 frame through cv::remap vs the banded plane warp, DIS flow at
// 480x270, and the flow input from the luma plane vs the BGR path it replaced.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>
#include <vector>

#include "dvs/engine/simd/level.hpp"
#include "dvs/video/flow_luma.hpp"
#include "dvs/video/i420_render.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"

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

// Argument 1: the DIS working height at 480 wide, 272 (the 60x34 model's, what dvs_run uses) or
// 270 (the 1080p aspect, whose finest level is not a whole quarter).
void BM_DisFlowPair(benchmark::State& state) {
  const auto preset = static_cast<dvs::video::FlowPreset>(state.range(0));
  const cv::Size size(480, static_cast<int>(state.range(1)));
  dvs::video::FlowEstimator est(size, preset);
  cv::Mat a, b;
  cv::cvtColor(frame(size, 2), a, cv::COLOR_BGR2GRAY);
  cv::warpAffine(a, b, cv::Matx23d(1, 0, 2.5, 0, 1, -1.5), a.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT_101);
  // Streaming like dvs_run: each push makes one gray (here already gray) and one flow pair.
  dvs::video::FlowPair f;
  est.push(a, f);
  bool odd = true;
  for (auto _ : state) {
    est.push(odd ? b : a, f);
    odd = !odd;
    benchmark::DoNotOptimize(f.forward.data);
  }
  state.SetLabel("forward + backward");
}
BENCHMARK(BM_DisFlowPair)->ArgsProduct({{0, 1, 2}, {272, 270}})->Unit(benchmark::kMillisecond);

// The baseline of BM_DisFlowPair: OpenCV's DIS called on the working size directly (what
// FlowEstimator did before it started DIS from the finest level's image), the same frames and
// the same streaming use (the gray frames made once, the flows' buffers kept).
void BM_DisFlowPairOpenCv(benchmark::State& state) {
  const int presets[] = {cv::DISOpticalFlow::PRESET_ULTRAFAST, cv::DISOpticalFlow::PRESET_FAST,
                         cv::DISOpticalFlow::PRESET_MEDIUM};
  const cv::Size size(480, static_cast<int>(state.range(1)));
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(presets[state.range(0)]);
  cv::Mat a, b;
  cv::cvtColor(frame(size, 2), a, cv::COLOR_BGR2GRAY);
  cv::warpAffine(a, b, cv::Matx23d(1, 0, 2.5, 0, 1, -1.5), a.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT_101);
  cv::Mat forward, backward;
  for (auto _ : state) {
    forward.release();  // DIS would take a flow as its initial guess
    backward.release();
    dis->calc(a, b, forward);
    dis->calc(b, a, backward);
    benchmark::DoNotOptimize(forward.data);
  }
}
BENCHMARK(BM_DisFlowPairOpenCv)
    ->ArgsProduct({{0, 1, 2}, {272, 270}})
    ->Unit(benchmark::kMillisecond);

void BM_RemapOnlyFloat(benchmark::State& state) {
  dvs::video::MeshRenderer r(k1080, {});
  const auto g = mild_grid();
  const cv::Mat in = frame(k1080, 1);
  cv::Mat gray_in;
  cv::cvtColor(in, gray_in, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  r.build_map(g);
  for (auto _ : state) {
    r.remap(gray_in, out);
    benchmark::ClobberMemory();
  }
  state.SetLabel("1080p luma plane, float map built once");
}
BENCHMARK(BM_RemapOnlyFloat)->Unit(benchmark::kMillisecond);

// A whole 4:2:0 frame (luma + both chroma planes) through one mesh: whole-frame maps then
// cv::remap (what dvs_run did before) against the banded render through dvs's plane warp.
void BM_RenderI420(benchmark::State& state) {
  const bool banded = state.range(0) != 0;
  dvs::video::RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  dvs::video::I420Renderer r(k1080, luma, chroma);
  cv::Mat in, out;
  cv::cvtColor(frame(k1080, 1), in, cv::COLOR_BGR2YUV_I420);
  dvs::video::WarpGrid g = mild_grid();
  g.span = dvs::video::GridSpan::kFrameEdges;
  for (auto _ : state) {
    if (banded) {
      r.render(g, in, out);
    } else {
      r.render_reference(g, in, out);
    }
    benchmark::ClobberMemory();
  }
  state.SetLabel(banded ? "dvs plane warp, banded" : "whole-frame maps + cv::remap");
}
BENCHMARK(BM_RenderI420)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// BM_RenderI420's banded render with the source cycling through `range(0)` distinct frames, so
// that with 16 (50 MB) every source comes cold from memory as dvs_run's decoded frames do.
void BM_RenderI420Sources(benchmark::State& state) {
  dvs::video::RenderOptions luma, chroma;
  luma.border_value = cv::Scalar::all(16);
  chroma.border_value = cv::Scalar::all(128);
  dvs::video::I420Renderer r(k1080, luma, chroma);
  std::vector<cv::Mat> in(static_cast<std::size_t>(state.range(0)));
  cv::Mat first;
  cv::cvtColor(frame(k1080, 1), first, cv::COLOR_BGR2YUV_I420);
  for (cv::Mat& m : in) {
    m = first.clone();
  }
  cv::Mat out;
  dvs::video::WarpGrid g = mild_grid();
  g.span = dvs::video::GridSpan::kFrameEdges;
  std::size_t k = 0;
  for (auto _ : state) {
    r.render(g, in[k], out);
    k = (k + 1) % in.size();
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RenderI420Sources)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond);

// The 1080p luma plane through dvs's plane warp at each SIMD level this CPU runs (and the plain
// per-pixel reference), coordinates included: compare with RemapOnlyFloat + BuildMapFloat.
void BM_WarpPlane(benchmark::State& state) {
  const auto levels = dvs::simd::compiled_levels();
  const bool reference = state.range(0) >= static_cast<int>(levels.size());
  const dvs::simd::Level level = reference ? levels.front() : levels[state.range(0)];
  if (!dvs::simd::cpu_supports(level)) {
    state.SkipWithError("this CPU cannot run the level");
    return;
  }
  dvs::video::MeshRenderer r(k1080, {});
  const auto g = mild_grid();
  cv::Mat gray_in;
  cv::cvtColor(frame(k1080, 1), gray_in, cv::COLOR_BGR2GRAY);
  cv::Mat out(k1080, CV_8UC1);
  r.prepare(g);
  for (auto _ : state) {
    if (reference) {
      r.warp_rows_reference(g, gray_in, out, 0, k1080.height);
    } else {
      r.warp_rows(g, gray_in, out, 0, k1080.height, level);
    }
    benchmark::ClobberMemory();
  }
  state.SetLabel(reference ? "reference" : std::string(dvs::simd::level_name(level)));
}
BENCHMARK(BM_WarpPlane)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// A 1080p test frame as a decoder hands it over (4:2:0 planes in one 8-bit Mat).
cv::Mat i420_frame_1080() {
  cv::Mat i420;
  cv::cvtColor(frame(k1080, 3), i420, cv::COLOR_BGR2YUV_I420);
  return i420;
}

// The luma plane of a decoded frame to the DIS input (box filter + level map), against the BGR
// path it replaced (4:2:0 -> BGR, area resize, BGR -> gray). The argument is the DIS height:
// 270 divides 1080 (whole 4x4 blocks), 272 (the 60x34 model's multiple) does not.
void BM_FlowInputLuma(benchmark::State& state) {
  const cv::Mat i420 = i420_frame_1080();
  const int h = static_cast<int>(state.range(0));
  cv::Mat gray;
  for (auto _ : state) {
    dvs::video::flow_luma(i420.rowRange(0, 1080), {8, false}, {480, h}, gray);
    benchmark::DoNotOptimize(gray.data);
  }
}
BENCHMARK(BM_FlowInputLuma)->Arg(270)->Arg(272)->Unit(benchmark::kMillisecond);

void BM_FlowInputBgr(benchmark::State& state) {
  const cv::Mat i420 = i420_frame_1080();
  cv::Mat back, small, gray;
  for (auto _ : state) {
    cv::cvtColor(i420, back, cv::COLOR_YUV2BGR_I420);
    cv::resize(back, small, {480, 270}, 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    benchmark::DoNotOptimize(gray.data);
  }
}
BENCHMARK(BM_FlowInputBgr)->Unit(benchmark::kMillisecond);

// The same BGR path with the conversion dvs_run used (libswscale, BgrConverter).
void BM_FlowInputBgrSws(benchmark::State& state) {
  const cv::Mat i420 = i420_frame_1080();
  cv::Mat back, small, gray;
  dvs::video::VideoInfo info;
  info.width = 1920;
  info.height = 1080;
  info.pix_fmt = "yuv420p";
  dvs::video::BgrConverter to_bgr(info);
  for (auto _ : state) {
    to_bgr.convert(i420, back);
    cv::resize(back, small, {480, 270}, 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    benchmark::DoNotOptimize(gray.data);
  }
}
BENCHMARK(BM_FlowInputBgrSws)->Unit(benchmark::kMillisecond);

}  // namespace
int main(int argc, char** argv) {
  // One thread: the figures are CPU cost per frame, what the pipeline's cores are shared by.
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
