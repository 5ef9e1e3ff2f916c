// Parse throughput of the sensor readers on in-memory logs (bytes/s and samples/s).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/core/sensors/plain_csv.hpp"
#include "dvs/core/sensors/text_fields.hpp"

namespace {

constexpr int kSamples = 20000;

dvs::core::SensorLog synthetic_log() {
  dvs::core::SensorLog log;
  for (int i = 0; i < kSamples; ++i) {
    log.gyro.push_back({1'000'000'000LL + i * 2'439'024LL,
                        {std::sin(i * 0.01), std::cos(i * 0.013), 0.1 * std::sin(i * 0.007)}});
  }
  return log;
}

std::string phone_text() {
  std::string out;
  char buf[160];
  for (int i = 0; i < kSamples; ++i) {
    std::snprintf(buf, sizeof buf, "%.18e,%.18e,%.18e,%.18e\n", std::sin(i * 0.01),
                  std::cos(i * 0.013), 0.1, 4328040.426741 + i * 0.002439024);
    out += buf;
  }
  return out;
}

void report(benchmark::State& state, std::size_t bytes) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kSamples));
}

void BM_PhoneGyro(benchmark::State& state) {
  const std::string text = phone_text();
  for (auto _ : state) {
    dvs::core::SensorLogBuilder b("bench");
    dvs::core::PhoneGyroParser p(b, "bench", {});
    dvs::core::for_each_line_in(text, [&](std::string_view l, std::size_t) { p.feed_line(l); });
    benchmark::DoNotOptimize(b.log().gyro.data());
  }
  report(state, text.size());
}
BENCHMARK(BM_PhoneGyro);

void BM_Gcsv(benchmark::State& state) {
  const std::string text = dvs::core::format_gcsv(synthetic_log(), {}, 1'000'000'000);
  for (auto _ : state) {
    auto g = dvs::core::parse_gcsv_text(text, "bench");
    benchmark::DoNotOptimize(g.log.gyro.data());
  }
  report(state, text.size());
}
BENCHMARK(BM_Gcsv);

void BM_PlainCsv(benchmark::State& state) {
  const std::string text = dvs::core::format_plain_csv(synthetic_log());
  for (auto _ : state) {
    auto log = dvs::core::parse_plain_csv_text(text, "bench");
    benchmark::DoNotOptimize(log.gyro.data());
  }
  report(state, text.size());
}
BENCHMARK(BM_PlainCsv);

void BM_ExactDecimalSeconds(benchmark::State& state) {
  const std::string name = "bench";
  const dvs::core::LineRef at{&name, 1};
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        dvs::core::parse_decimal_scaled("4.328040426741000265e+06", 9, at, "t"));
  }
}
BENCHMARK(BM_ExactDecimalSeconds);

}  // namespace

BENCHMARK_MAIN();
