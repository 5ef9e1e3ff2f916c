// Per-layer and whole-step benchmarks of the design network (§4.6) at its real shapes, one
// thread. Extra flags before the Google Benchmark ones:
//   --peak_seconds=S   duration of the FMA-peak measurement (default 3)
//   --export=DIR       write weights.dvsw, inputs and our outputs for bench/pytorch/compare.py
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "dvs/engine/autodiff/tape.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/engine/nn/network.hpp"
#include "dvs/engine/simd/dispatch.hpp"
#include "fma_peak.hpp"

namespace {

using namespace dvs::engine;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kSeed = 1;

// This thread's CPU time: the machine is shared, so wall time measures the neighbours too.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// GFLOP/s of the FMA loop at the best level, measured over `seconds`.
double measure_peak_gflops(double seconds) {
  const dvs::simd::Level level = dvs::simd::best_level();
  return dvs::simd::with_level(level, [&](auto l) {
    using Peak = dvs::bench::FmaPeak<l.value>;
    std::int64_t iters = 1 << 20;
    volatile float sink = Peak::run(iters);  // warm up the clock
    double best = 0;
    const auto stop = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < stop) {
      const double t0 = thread_seconds();
      sink = Peak::run(iters);
      const double dt = thread_seconds() - t0;
      best = std::max(best, 2.0 * 12 * Peak::lanes() * double(iters) / dt / 1e9);
      if (dt < 0.05) {
        iters *= 2;
      }
    }
    (void)sink;
    return best;
  });
}

struct Inputs {
  std::vector<float> flow, poses;
};

Inputs make_inputs(const nn::NetworkConfig& c, int n) {
  nn::Rng rng(77);
  Inputs in;
  in.flow.resize(std::size_t(n) * c.in_channels * c.in_h * c.in_w);
  for (auto& v : in.flow) {
    v = rng.uniform(-1.0f, 1.0f);
  }
  in.poses.resize(std::size_t(n) * c.pose_features);
  for (auto& v : in.poses) {
    v = rng.uniform(-1.0f, 1.0f);
  }
  return in;
}

// Runs `body` per iteration; reports ms (thread CPU time per iteration), GFLOP/s (when
// flops > 0), the fraction of the FMA peak, and GB/s (when bytes > 0).
void run_timed(benchmark::State& state, Tape& tape, double flops, double bytes, double peak,
               const std::function<void()>& body) {
  body();  // warm: the arena grows, weights are packed
  body();  // the arena is now one block of the step's size
  // One clock read per run, not per iteration: reading the thread CPU clock is a system call here
  // (about a microsecond), which would swamp the small layers.
  const double t0 = thread_seconds();
  for (auto _ : state) {
    body();
  }
  const double seconds = thread_seconds() - t0;
  const double per_iter = seconds / double(state.iterations());
  state.counters["ms"] = per_iter * 1e3;
  if (flops > 0) {
    state.counters["GFLOP/s"] = flops / per_iter / 1e9;
    state.counters["peak_frac"] = flops / per_iter / 1e9 / peak;
  }
  if (bytes > 0) {
    state.counters["GB/s"] = bytes / per_iter / 1e9;
  }
  state.counters["arena_MB"] = double(tape.arena_bytes_peak()) / 1e6;
}

struct Bench {
  nn::NetworkConfig config;
  nn::Network net{config};
  double peak = 0;
  Bench() { net.init(kSeed); }
};

void register_layers(Bench& b) {
  const nn::NetworkConfig& c = b.config;
  const double peak = b.peak;
  // Encoder stages: conv_i + ReLU (+ the following max-pool, fused) at each stage's input size.
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
    const int h = c.stage_h(int(i)), w = c.stage_w(int(i));
    const bool pooled = i + 1 < c.conv_channels.size();
    const std::string name = "encoder/stage" + std::to_string(i) + "/conv" + std::to_string(cin) +
                             "to" + std::to_string(c.conv_channels[i]) + "_" + std::to_string(h) +
                             "x" + std::to_string(w) + (pooled ? "_relu_pool" : "_relu");
    benchmark::RegisterBenchmark(
        name.c_str(), [&b, i, cin, h, w, pooled, peak](benchmark::State& st) {
          Tape tape(false);
          nn::Rng rng(5);
          std::vector<float> x(std::size_t(cin) * h * w);
          for (auto& v : x) {
            v = rng.uniform(-1.0f, 1.0f);
          }
          const double flops = 2.0 * cin * b.config.conv_channels[i] * 9.0 * h * w;
          run_timed(st, tape, flops, 0, peak, [&] {
            tape.clear();
            const Var in = tape.constant(x.data(), Shape::nchw(1, cin, h, w));
            const Var y = pooled ? b.net.convs[i].forward_relu_pool(tape, in, b.config.pool)
                                 : b.net.convs[i].forward(tape, in, true);
            benchmark::DoNotOptimize(tape.data(y));
          });
        });
  }
  auto linear = [&b, peak](const std::string& name, const nn::Linear& layer, bool relu) {
    benchmark::RegisterBenchmark(name.c_str(), [&layer, relu, peak](benchmark::State& st) {
      Tape tape(false);
      std::vector<float> x(std::size_t(layer.in), 0.5f);
      run_timed(st, tape, 2.0 * layer.in * layer.out, 4.0 * layer.in * layer.out, peak, [&] {
        tape.clear();
        benchmark::DoNotOptimize(
            tape.data(layer.forward(tape, tape.constant(x.data(), Shape::nc(1, layer.in)), relu)));
      });
    });
  };
  linear("encoder/fc128to64_relu", b.net.code_fc, true);
  for (std::size_t i = 0; i < b.net.cells.size(); ++i) {
    for (int n : {1, 16}) {
      const auto& cell = b.net.cells[i];
      const std::string name = "head/lstm" + std::to_string(i) + "_" + std::to_string(cell.in) +
                               "to" + std::to_string(cell.hidden) + "_b" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [&cell, n, peak](benchmark::State& st) {
        Tape tape(false);
        std::vector<float> x(std::size_t(n) * cell.in, 0.5f), h(std::size_t(n) * cell.hidden, 0.1f),
            cs(std::size_t(n) * cell.hidden, 0.1f);
        const ops::LstmShape s{n, cell.in, cell.hidden};
        run_timed(st, tape, s.flops(), s.weight_bytes(), peak, [&] {
          tape.clear();
          const auto out = cell.forward(tape, tape.constant(x.data(), Shape::nc(n, cell.in)),
                                        {tape.constant(h.data(), Shape::nc(n, cell.hidden)),
                                         tape.constant(cs.data(), Shape::nc(n, cell.hidden))});
          benchmark::DoNotOptimize(tape.data(out.h));
        });
      });
    }
  }
  linear("head/fc512to256_relu", b.net.fc1, true);
  linear("head/fc256to4", b.net.fc2, false);
}

// Backward of each layer alone, as training runs it: the forward on a recording tape (the
// layer's input requires grad except for the first conv, whose input is the flow), a gradient
// seeded on the output, and only tape.backward() timed. ms = backward per call.
void run_backward(benchmark::State& state, const std::function<Var(Tape&)>& forward) {
  Tape tape(true);
  auto once = [&]() {
    tape.clear();
    const Var y = forward(tape);
    float* g = tape.grad(y);
    const std::size_t n = static_cast<std::size_t>(tape.shape(y).numel());
    for (std::size_t i = 0; i < n; ++i) {
      g[i] = (i % 3 == 0) ? -0.5f : 1.0f;
    }
    const double t0 = thread_seconds();
    tape.backward();
    return thread_seconds() - t0;
  };
  once();
  once();
  double seconds = 0;
  for (auto _ : state) {
    seconds += once();
  }
  state.counters["ms"] = seconds / double(state.iterations()) * 1e3;
}

// An input that requires grad (so the layer computes its input gradient, as inside the net).
Var trainable_input(Tape& tape, const std::vector<float>& x, const Shape& s) {
  const Var v = tape.make(s, true);
  std::memcpy(tape.mutable_data(v), x.data(), x.size() * sizeof(float));
  return v;
}

void register_backward(Bench& b) {
  const nn::NetworkConfig& c = b.config;
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
    const int h = c.stage_h(int(i)), w = c.stage_w(int(i));
    const bool pooled = i + 1 < c.conv_channels.size();
    const std::string name = "backward/stage" + std::to_string(i) + "/conv" + std::to_string(cin) +
                             "to" + std::to_string(c.conv_channels[i]) + "_" + std::to_string(h) +
                             "x" + std::to_string(w) + (pooled ? "_relu_pool" : "_relu");
    benchmark::RegisterBenchmark(name.c_str(), [&b, i, cin, h, w, pooled](benchmark::State& st) {
      nn::Rng rng(5);
      std::vector<float> x(std::size_t(cin) * h * w);
      for (auto& v : x) {
        v = rng.uniform(-1.0f, 1.0f);
      }
      run_backward(st, [&](Tape& tape) {
        const Shape s = Shape::nchw(1, cin, h, w);
        const Var in = i == 0 ? tape.constant(x.data(), s) : trainable_input(tape, x, s);
        return pooled ? b.net.convs[i].forward_relu_pool(tape, in, b.config.pool)
                      : b.net.convs[i].forward(tape, in, true);
      });
    });
  }
  auto linear = [](const std::string& name, const nn::Linear& layer, bool relu) {
    benchmark::RegisterBenchmark(name.c_str(), [&layer, relu](benchmark::State& st) {
      std::vector<float> x(std::size_t(layer.in), 0.5f);
      run_backward(st, [&](Tape& tape) {
        return layer.forward(tape, trainable_input(tape, x, Shape::nc(1, layer.in)), relu);
      });
    });
  };
  linear("backward/encoder_fc128to64_relu", b.net.code_fc, true);
  for (std::size_t i = 0; i < b.net.cells.size(); ++i) {
    for (int n : {1, 16}) {
      const auto& cell = b.net.cells[i];
      const std::string name = "backward/lstm" + std::to_string(i) + "_" + std::to_string(cell.in) +
                               "to" + std::to_string(cell.hidden) + "_b" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [&cell, n](benchmark::State& st) {
        nn::Rng rng(9);
        std::vector<float> x(std::size_t(n) * cell.in), h(std::size_t(n) * cell.hidden),
            cs(std::size_t(n) * cell.hidden);
        for (auto* v : {&x, &h, &cs}) {
          for (auto& e : *v) {
            e = rng.uniform(-0.5f, 0.5f);
          }
        }
        run_backward(st, [&](Tape& tape) {
          const auto out = cell.forward(tape, trainable_input(tape, x, Shape::nc(n, cell.in)),
                                        {trainable_input(tape, h, Shape::nc(n, cell.hidden)),
                                         trainable_input(tape, cs, Shape::nc(n, cell.hidden))});
          return out.h;
        });
      });
    }
  }
  linear("backward/head_fc512to256_relu", b.net.fc1, true);
  linear("backward/head_fc256to4", b.net.fc2, false);
}

double step_flops(const nn::NetworkConfig& c, int n) {
  double f = 0;
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
    f += 2.0 * cin * c.conv_channels[i] * 9.0 * c.stage_h(int(i)) * c.stage_w(int(i));
  }
  f += 2.0 * c.encoder_features() * c.code;
  int in = c.pose_features + c.code;
  for (int h : c.lstm_hidden) {
    f += 2.0 * 4 * h * (in + h);
    in = h;
  }
  f += 2.0 * in * c.fc_hidden + 2.0 * c.fc_hidden * c.out;
  return f * n;
}

void register_steps(Bench& b) {
  const double peak = b.peak;
  for (int n : {1, 16}) {
    for (bool train : {false, true}) {
      const std::string name = std::string("step/") + (train ? "forward_backward" : "forward") +
                               "_b" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [&b, n, train, peak](benchmark::State& st) {
        const nn::NetworkConfig& c = b.config;
        const Inputs in = make_inputs(c, n);
        Tape tape(train);
        nn::Network::State state;
        const double flops = step_flops(c, n) * (train ? 3.0 : 1.0);  // backward ~ 2x forward
        run_timed(st, tape, flops, 0, peak, [&] {
          tape.clear();
          state = b.net.zero_state(tape, n);
          const Var q = b.net.step(
              tape, tape.constant(in.flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)),
              tape.constant(in.poses.data(), Shape::nc(n, c.pose_features)), state);
          if (train) {
            float* g = tape.grad(q);
            for (int i = 0; i < n * 4; ++i) {
              g[i] = 1.0f;
            }
            tape.backward();
          }
          benchmark::DoNotOptimize(tape.data(q));
        });
      });
    }
  }
  // A training clip as the design trains it: 50 steps at batch 16 on one tape, then backward.
  // Reports the tape's memory (values + saved data after the forward pass), the peak with the
  // gradients, and the largest per-op working memory. The flow inputs are the caller's memory
  // and referenced, not copied (their size is reported separately).
  benchmark::RegisterBenchmark(
      "tape/clip50_b16_forward_backward",
      [&b](benchmark::State& st) {
        const nn::NetworkConfig& c = b.config;
        const int n = 16, steps = 50;
        const Inputs in = make_inputs(c, n);
        for (auto _ : st) {
          Tape tape(true);
          auto state = b.net.zero_state(tape, n);
          std::vector<Var> outs;
          for (int t = 0; t < steps; ++t) {
            outs.push_back(b.net.step(
                tape, tape.constant(in.flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)),
                tape.constant(in.poses.data(), Shape::nc(n, c.pose_features)), state));
          }
          st.counters["tape_MB"] = double(tape.arena_bytes_in_use()) / 1e6;
          st.counters["nodes"] = double(tape.node_count());
          for (Var q : outs) {
            float* g = tape.grad(q);
            for (int i = 0; i < n * 4; ++i) {
              g[i] = 1.0f;
            }
          }
          tape.backward();
          st.counters["with_grads_MB"] = double(tape.arena_bytes_peak()) / 1e6;
          st.counters["op_temp_MB"] = double(tape.temp_bytes_peak()) / 1e6;
          st.counters["inputs_MB"] = double(in.flow.size() * sizeof(float)) * steps / 1e6;
        }
      })
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  // Measured again here (not just the start-up best) so that with --benchmark_repetitions the
  // peak gets a median from the same run, under the same load, as the layers.
  benchmark::RegisterBenchmark("fma_peak/12_accumulators", [peak](benchmark::State& st) {
    const double gflops = dvs::simd::with_level(dvs::simd::best_level(), [&](auto l) {
      using Peak = dvs::bench::FmaPeak<l.value>;
      const std::int64_t iters = 1 << 22;
      volatile float sink = 0;
      const double t0 = thread_seconds();
      std::int64_t runs = 0;
      for (auto _ : st) {
        sink = Peak::run(iters);
        ++runs;
      }
      (void)sink;
      const double dt = thread_seconds() - t0;
      return 2.0 * 12 * Peak::lanes() * double(iters) * double(runs) / dt / 1e9;
    });
    st.counters["GFLOP/s"] = gflops;
    st.counters["startup_best_GFLOP/s"] = peak;
  });
}

void write_floats(const std::string& path, const float* p, std::size_t n) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(p), std::streamsize(n * sizeof(float)));
}

// Weights, one batch-1 input, and our outputs after the encoder, each LSTM and the head.
int export_case(Bench& b, const std::string& dir) {
  const nn::NetworkConfig& c = b.config;
  io::save_weights(dir + "/weights.dvsw", io::network_weights(b.net, {{"note", "bench seed 1"}}));
  const Inputs in = make_inputs(c, 1);
  write_floats(dir + "/flow.f32", in.flow.data(), in.flow.size());
  write_floats(dir + "/poses.f32", in.poses.data(), in.poses.size());
  Tape tape(false);
  auto state = b.net.zero_state(tape, 1);
  const Var flow = tape.constant(in.flow.data(), Shape::nchw(1, c.in_channels, c.in_h, c.in_w));
  const Var code = b.net.encode(tape, flow);
  write_floats(dir + "/ours_code.f32", tape.data(code), std::size_t(c.code));
  // Two consecutive steps, so the recurrent path is compared too.
  std::vector<float> q;
  for (int t = 0; t < 2; ++t) {
    const Var out = b.net.step(
        tape, flow, tape.constant(in.poses.data(), Shape::nc(1, c.pose_features)), state);
    q.insert(q.end(), tape.data(out), tape.data(out) + 4);
  }
  write_floats(dir + "/ours_h_last.f32", tape.data(state.back().h),
               std::size_t(c.lstm_hidden.back()));
  write_floats(dir + "/ours_q.f32", q.data(), q.size());
  std::printf("exported to %s\n", dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  double peak_seconds = 3.0;
  std::string export_dir;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--peak_seconds=", 15) == 0) {
      peak_seconds = std::stod(argv[i] + 15);
    } else if (std::strncmp(argv[i], "--export=", 9) == 0) {
      export_dir = argv[i] + 9;
    } else {
      rest.push_back(argv[i]);
    }
  }
  Bench b;
  if (!export_dir.empty()) {
    return export_case(b, export_dir);
  }
  b.peak = measure_peak_gflops(peak_seconds);
  std::printf("FMA peak (%s, 12 accumulators, %.1f s): %.1f GFLOP/s\n",
              std::string(dvs::simd::level_name(dvs::simd::best_level())).c_str(), peak_seconds,
              b.peak);
  register_layers(b);
  register_backward(b);
  register_steps(b);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
