#include <benchmark/benchmark.h>

#include <vector>

#include "dvs/engine/kernels/dot.hpp"

namespace {

void run_dot(benchmark::State& state, dvs::simd::Level level, bool reference) {
  if (!reference && !dvs::simd::cpu_supports(level)) {
    state.SkipWithError("CPU lacks this instruction set");
    return;
  }
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<float> a(n, 1.0f), b(n, 0.5f);
  for (auto _ : state) {
    float r = reference ? dvs::kernels::dot_reference(a.data(), b.data(), n)
                        : dvs::kernels::dot(a.data(), b.data(), n, level);
    benchmark::DoNotOptimize(r);
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * static_cast<double>(n),
                                                 benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
}

void register_all() {
  benchmark::RegisterBenchmark(
      "dot/reference", [](benchmark::State& s) { run_dot(s, dvs::simd::Level::kSse2, true); })
      ->Arg(512)
      ->Arg(4096);
  for (dvs::simd::Level level : dvs::simd::compiled_levels()) {
    const std::string name = "dot/" + std::string(dvs::simd::level_name(level));
    benchmark::RegisterBenchmark(name.c_str(),
                                 [level](benchmark::State& s) { run_dot(s, level, false); })
        ->Arg(512)
        ->Arg(4096);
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
