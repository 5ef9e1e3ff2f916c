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
#include <memory>
#include <string>
#include <thread>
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

// ---- FLOP counts: the multiply-adds of the taps and products actually computed ----
// A 3x3 tap counts where it falls inside the image (the kernels skip, or compute as zeros, the
// others), summed over the output pixels that are computed: with a k x k pool in floor mode only
// the rows and columns that some window covers. So the 1x1 stage counts 1 tap of 9 and the 4x7
// stage 10 x 19 of 4 x 7 x 9.
double conv_taps(int h, int w, int rows, int cols) {
  auto inside = [](int p, int n) { return (p > 0 ? 1 : 0) + 1 + (p + 1 < n ? 1 : 0); };
  double ty = 0, tx = 0;
  for (int y = 0; y < rows; ++y) {
    ty += inside(y, h);
  }
  for (int x = 0; x < cols; ++x) {
    tx += inside(x, w);
  }
  return ty * tx;
}

// Forward of conv stage i (+ ReLU, + the fused pool when pooled) at batch n.
double conv_stage_flops(const nn::NetworkConfig& c, std::size_t i, int n) {
  const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
  const int h = c.stage_h(int(i)), w = c.stage_w(int(i));
  const bool pooled = i + 1 < c.conv_channels.size();
  const int rows = pooled ? h / c.pool * c.pool : h, cols = pooled ? w / c.pool * c.pool : w;
  return 2.0 * n * cin * c.conv_channels[i] * conv_taps(h, w, rows, cols);
}

// Backward of conv stage i as it runs: a pooled stage visits one pixel per window (the winner,
// only where the pooled output is positive: counted here for every window, so this is an upper
// bound) for dweight and, except for the first stage (its input is the flow), for dx; the last
// stage runs a direct loop over its (nonzero) output gradients, also counted for all of them.
double conv_stage_backward_flops(const nn::NetworkConfig& c, std::size_t i, int n) {
  const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
  const int h = c.stage_h(int(i)), w = c.stage_w(int(i));
  const int products = i == 0 ? 1 : 2;  // dweight (+ dx)
  if (i + 1 < c.conv_channels.size()) {
    const double windows = double(n) * c.conv_channels[i] * (h / c.pool) * (w / c.pool);
    return windows * products * 2.0 * cin * 9.0;
  }
  return products * 2.0 * n * cin * c.conv_channels[i] * conv_taps(h, w, h, w);
}

// Forward of the products after the convs (code layer, LSTMs, head) at batch n.
double dense_flops(const nn::NetworkConfig& c, int n) {
  double f = 2.0 * n * c.encoder_features() * c.code;
  int in = c.pose_features + c.code;
  for (int h : c.lstm_hidden) {
    f += 2.0 * n * 4 * h * (in + h);
    in = h;
  }
  return f + 2.0 * n * (in * c.fc_hidden + c.fc_hidden * c.out);
}

// Forward of the whole step at batch n.
double step_flops(const nn::NetworkConfig& c, int n) {
  double f = dense_flops(c, n);
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    f += conv_stage_flops(c, i, n);
  }
  return f;
}

// Backward of the step as it runs: every linear and LSTM product twice (input and weight
// gradient; the code layer's input gradient included, it feeds the last conv), except the
// LSTMs' state gradient dh of a first step (its state is a constant), the convs as above.
double step_backward_flops(const nn::NetworkConfig& c, int n, bool first_step) {
  double f = 2.0 * dense_flops(c, n);
  if (first_step) {
    for (int h : c.lstm_hidden) {
      f -= 2.0 * n * 4 * h * h;
    }
  }
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    f += conv_stage_backward_flops(c, i, n);
  }
  return f;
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
    // The same forward on a recording tape, as training runs it: the pooled stages keep their
    // argmax ("encoder_train/...").
    for (bool train : {false, true}) {
      const std::string prefix = train ? "encoder_train/" : "encoder/";
      benchmark::RegisterBenchmark(
          (prefix + name.substr(8)).c_str(),
          [&b, i, cin, h, w, pooled, peak, train](benchmark::State& st) {
            Tape tape(train);
            nn::Rng rng(5);
            std::vector<float> x(std::size_t(cin) * h * w);
            for (auto& v : x) {
              v = rng.uniform(-1.0f, 1.0f);
            }
            const double flops = conv_stage_flops(b.config, i, 1);
            run_timed(st, tape, flops, 0, peak, [&] {
              tape.clear();
              const Var in = tape.constant(x.data(), Shape::nchw(1, cin, h, w));
              const Var y = pooled ? b.net.convs[i].forward_relu_pool(tape, in, b.config.pool)
                                   : b.net.convs[i].forward(tape, in, true);
              benchmark::DoNotOptimize(tape.data(y));
            });
          });
    }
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
// seeded on the output, and only tape.backward() timed. ms = backward per call; GFLOP/s from
// the backward's FLOPs as it runs (conv_stage_backward_flops for the convs).
void run_backward(benchmark::State& state, double flops, double peak,
                  const std::function<Var(Tape&)>& forward) {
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
  const double per_iter = seconds / double(state.iterations());
  state.counters["ms"] = per_iter * 1e3;
  state.counters["GFLOP/s"] = flops / per_iter / 1e9;
  state.counters["peak_frac"] = flops / per_iter / 1e9 / peak;
}

// An input that requires grad (so the layer computes its input gradient, as inside the net).
Var trainable_input(Tape& tape, const std::vector<float>& x, const Shape& s) {
  const Var v = tape.make(s, true);
  std::memcpy(tape.mutable_data(v), x.data(), x.size() * sizeof(float));
  return v;
}

void register_backward(Bench& b) {
  const nn::NetworkConfig& c = b.config;
  const double peak = b.peak;
  for (std::size_t i = 0; i < c.conv_channels.size(); ++i) {
    const int cin = i == 0 ? c.in_channels : c.conv_channels[i - 1];
    const int h = c.stage_h(int(i)), w = c.stage_w(int(i));
    const bool pooled = i + 1 < c.conv_channels.size();
    const std::string name = "backward/stage" + std::to_string(i) + "/conv" + std::to_string(cin) +
                             "to" + std::to_string(c.conv_channels[i]) + "_" + std::to_string(h) +
                             "x" + std::to_string(w) + (pooled ? "_relu_pool" : "_relu");
    benchmark::RegisterBenchmark(
        name.c_str(), [&b, i, cin, h, w, pooled, peak](benchmark::State& st) {
          nn::Rng rng(5);
          std::vector<float> x(std::size_t(cin) * h * w);
          for (auto& v : x) {
            v = rng.uniform(-1.0f, 1.0f);
          }
          run_backward(st, conv_stage_backward_flops(b.config, i, 1), peak, [&](Tape& tape) {
            const Shape s = Shape::nchw(1, cin, h, w);
            const Var in = i == 0 ? tape.constant(x.data(), s) : trainable_input(tape, x, s);
            return pooled ? b.net.convs[i].forward_relu_pool(tape, in, b.config.pool)
                          : b.net.convs[i].forward(tape, in, true);
          });
        });
  }
  auto linear = [peak](const std::string& name, const nn::Linear& layer, bool relu) {
    benchmark::RegisterBenchmark(name.c_str(), [&layer, relu, peak](benchmark::State& st) {
      std::vector<float> x(std::size_t(layer.in), 0.5f);
      run_backward(st, 4.0 * layer.in * layer.out, peak, [&](Tape& tape) {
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
      benchmark::RegisterBenchmark(name.c_str(), [&cell, n, peak](benchmark::State& st) {
        nn::Rng rng(9);
        std::vector<float> x(std::size_t(n) * cell.in), h(std::size_t(n) * cell.hidden),
            cs(std::size_t(n) * cell.hidden);
        for (auto* v : {&x, &h, &cs}) {
          for (auto& e : *v) {
            e = rng.uniform(-0.5f, 0.5f);
          }
        }
        run_backward(
            st, 2.0 * ops::LstmShape{n, cell.in, cell.hidden}.flops(), peak, [&](Tape& tape) {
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
        const double flops = step_flops(c, n) + (train ? step_backward_flops(c, n, true) : 0.0);
        run_timed(st, tape, flops, 0, peak, [&] {
          tape.clear();
          state = b.net.zero_state(tape, n);
          const Var q = b.net.step(
              tape, tape.constant(in.flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)),
              tape.constant(in.poses.data(), Shape::nc(n, c.pose_features)), state);
          if (train) {
            // Fresh gradients per step, as PyTorch's side sets grad = None.
            b.net.zero_grad();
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
  // A training clip as the design trains it: 50 steps at batch 16 (and 1) on one tape, then
  // backward.
  // Reports the tape's memory (values + saved data after the forward pass), the peak with the
  // gradients, and the largest per-op working memory. The flow inputs are the caller's memory and
  // referenced, not copied (their size is reported separately). The tape is warmed by one clip
  // first, as a training worker's is (its memory is kept from one update to the next); ms is
  // the thread CPU time of the second clip.
  for (int n : {1, 16}) {
    benchmark::RegisterBenchmark(
        ("tape/clip50_b" + std::to_string(n) + "_forward_backward").c_str(),
        [&b, n](benchmark::State& st) {
          const nn::NetworkConfig& c = b.config;
          const int steps = 50;
          const Inputs in = make_inputs(c, n);
          Tape tape(true);
          auto run = [&] {
            tape.clear();
            auto state = b.net.zero_state(tape, n);
            std::vector<Var> outs;
            for (int t = 0; t < steps; ++t) {
              outs.push_back(b.net.step(
                  tape,
                  tape.constant(in.flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)),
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
          };
          run();  // grows the arena
          run();  // the arena's consolidated block is touched the first time
          double seconds = 0;
          for (auto _ : st) {
            const double t0 = thread_seconds();
            run();
            seconds += thread_seconds() - t0;
            st.counters["with_grads_MB"] = double(tape.arena_bytes_peak()) / 1e6;
            st.counters["op_temp_MB"] = double(tape.temp_bytes_peak()) / 1e6;
            st.counters["inputs_MB"] = double(in.flow.size() * sizeof(float)) * steps / 1e6;
          }
          st.counters["ms"] = seconds / double(st.iterations()) * 1e3;
        })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
  }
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

// One training update's network work as dvs_train's Trainer runs it: the 16 clips of 50 steps
// split into contiguous parts, one per worker thread, each worker with its own copy of the
// network and its own (warm) tape, forward over the clip then backward; the loss and the Adam
// step are left out. Every step of a clip sees the same flow (referenced, as on the trainer's
// tape). s_per_update is wall time (the threads run at once), cpu_s the process CPU time of the
// update; with the machine shared, compare them with the 1-thread run of the same binary.
double process_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct TrainWorker {
  nn::Network net;
  Tape tape{true};
  Inputs in;
  int n;
  TrainWorker(const nn::NetworkConfig& c, int rows) : net(c), in(make_inputs(c, rows)), n(rows) {
    net.init(kSeed);
  }
  void update(int steps) {
    const nn::NetworkConfig& c = net.config();
    tape.clear();
    net.zero_grad();
    auto state = net.zero_state(tape, n);
    std::vector<Var> outs;
    for (int t = 0; t < steps; ++t) {
      outs.push_back(net.step(
          tape, tape.constant(in.flow.data(), Shape::nchw(n, c.in_channels, c.in_h, c.in_w)),
          tape.constant(in.poses.data(), Shape::nc(n, c.pose_features)), state));
    }
    for (Var q : outs) {
      float* g = tape.grad(q);
      for (int i = 0; i < n * 4; ++i) {
        g[i] = 1.0f;
      }
    }
    tape.backward();
  }
};

void register_training(const nn::NetworkConfig& paper) {
  nn::NetworkConfig small_flow = paper;  // the paper head over the shipped model's 60x34 flow
  small_flow.in_h = 34;
  small_flow.in_w = 60;
  small_flow.conv_channels = {8, 16, 32};
  for (const nn::NetworkConfig& c : {paper, small_flow}) {
    for (int threads : {1, 2}) {
      const std::string name = "train/update_16x50_" + std::to_string(c.in_w) + "x" +
                               std::to_string(c.in_h) + "_threads" + std::to_string(threads);
      benchmark::RegisterBenchmark(
          name.c_str(),
          [c, threads](benchmark::State& st) {
            const int batch = 16, steps = 50;
            std::vector<std::unique_ptr<TrainWorker>> workers;
            for (int t = 0; t < threads; ++t) {
              workers.push_back(std::make_unique<TrainWorker>(
                  c, batch * (t + 1) / threads - batch * t / threads));
            }
            auto update = [&] {
              std::vector<std::thread> pool;
              for (int t = 1; t < threads; ++t) {
                pool.emplace_back([&, t] { workers[std::size_t(t)]->update(steps); });
              }
              workers[0]->update(steps);
              for (auto& th : pool) {
                th.join();
              }
            };
            update();  // warm: the tapes grow to the clip's size,
            update();  // then their consolidated blocks are touched once
            double wall = 0, cpu = 0;
            for (auto _ : st) {
              const auto t0 = Clock::now();
              const double c0 = process_seconds();
              update();
              cpu += process_seconds() - c0;
              wall += std::chrono::duration<double>(Clock::now() - t0).count();
            }
            const double it = double(st.iterations());
            st.counters["s_per_update"] = wall / it;
            st.counters["updates_per_s"] = it / wall;
            st.counters["cpu_s"] = cpu / it;
          })
          ->Iterations(2)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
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
  register_training(b.config);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
