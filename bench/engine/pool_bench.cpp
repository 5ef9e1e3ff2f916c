// Max-pool backward at the design's first-stage shape (8 planes of 268x480 into 67x120, k = 4):
// the reference scatter against the dispatched kernel, same data, same run.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "dvs/engine/ops/pool.hpp"
#include "dvs/engine/simd/level.hpp"

namespace {

using namespace dvs::engine;

void run_pool_backward(benchmark::State& state, dvs::simd::Level level, bool reference) {
  if (!reference && !dvs::simd::cpu_supports(level)) {
    state.SkipWithError("CPU lacks this instruction set");
    return;
  }
  const ops::MaxPoolShape s{8, 268, 480, 4};
  const std::size_t in = std::size_t(s.planes) * s.h * s.w;
  const std::size_t out = std::size_t(s.planes) * s.out_h() * s.out_w();
  std::vector<float> dy(out), dx(in, 0.0f);
  std::vector<std::uint8_t> arg(out);
  std::uint64_t z = 12345;
  for (std::size_t i = 0; i < out; ++i) {
    z = z * 6364136223846793005ull + 1442695040888963407ull;
    arg[i] = static_cast<std::uint8_t>((z >> 33) % 16);
    dy[i] = static_cast<float>((z >> 40) & 0xff) / 255.0f - 0.5f;
  }
  for (auto _ : state) {
    if (reference) {
      ops::maxpool_backward_reference(s, dy.data(), arg.data(), dx.data());
    } else {
      ops::maxpool_backward(s, dy.data(), arg.data(), dx.data(), level);
    }
    benchmark::DoNotOptimize(dx.data());
  }
  state.counters["windows/s"] = benchmark::Counter(
      double(out), benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

void register_all() {
  benchmark::RegisterBenchmark("maxpool_backward/8x268x480_k4/reference", [](benchmark::State& s) {
    run_pool_backward(s, dvs::simd::Level::kSse2, true);
  });
  for (dvs::simd::Level level : dvs::simd::compiled_levels()) {
    const std::string name =
        "maxpool_backward/8x268x480_k4/" + std::string(dvs::simd::level_name(level));
    benchmark::RegisterBenchmark(
        name.c_str(), [level](benchmark::State& s) { run_pool_backward(s, level, false); });
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
