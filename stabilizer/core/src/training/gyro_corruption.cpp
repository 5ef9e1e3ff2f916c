#include "dvs/core/training/gyro_corruption.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "dvs/core/motion/gyro_integration.hpp"

namespace dvs::core::training {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

// splitmix64: a small generator whose sequence is fixed by its seed on every platform (the
// standard library's distributions are not).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() {  // (0, 1)
    return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double normal() {  // Box–Muller, one value per call
    const double u = uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
  }
  Eigen::Vector3d normal3() {
    const double x = normal(), y = normal(), z = normal();
    return {x, y, z};
  }

 private:
  std::uint64_t state_;
};

double number(const std::string& key, const std::string& value, double lo, double hi) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream m;
    m << "gyro corruption: " << key << "=" << value << ": expected a number in [" << lo << ", "
      << hi << "]";
    throw std::invalid_argument(m.str());
  }
  return v;
}

}  // namespace

GyroCorruption parse_gyro_corruption(const std::string& spec) {
  GyroCorruption c;
  std::stringstream in(spec);
  std::string kv;
  while (std::getline(in, kv, ',')) {
    if (kv.empty()) {
      continue;
    }
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("gyro corruption: '" + kv + "': expected KEY=VALUE");
    }
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (key == "noise") {
      c.noise_dps = number(key, value, 0.0, 1000.0);
    } else if (key == "bias") {
      c.bias_dps = number(key, value, 0.0, 1000.0);
    } else if (key == "walk") {
      c.bias_walk_dps = number(key, value, 0.0, 1000.0);
    } else if (key == "offset") {
      c.offset_ms = number(key, value, 0.0, 1000.0);
    } else if (key == "prob") {
      c.probability = number(key, value, 0.0, 1.0);
    } else if (key == "seed") {
      c.seed = static_cast<std::uint64_t>(number(key, value, 0.0, 9.0e15));
    } else {
      throw std::invalid_argument("gyro corruption: unknown key '" + key +
                                  "' (noise, bias, walk, offset, seed, prob)");
    }
  }
  return c;
}

std::string to_string(const GyroCorruption& c) {
  char b[256];
  std::snprintf(b, sizeof b, "noise=%g,bias=%g,walk=%g,offset=%g,seed=%llu,prob=%g", c.noise_dps,
                c.bias_dps, c.bias_walk_dps, c.offset_ms, static_cast<unsigned long long>(c.seed),
                c.probability);
  return b;
}

std::vector<GyroSample> corrupt_gyro(std::span<const GyroSample> gyro, const GyroCorruption& c,
                                     std::uint64_t stream, CorruptionDraw* draw) {
  Draws rng(c.seed * 0xD1B54A32D192ED03ULL ^ (stream + 1) * 0x9E3779B97F4A7C15ULL);
  // Fixed draw order: offset, initial bias, then per sample (walk, noise), so a draw's values do
  // not depend on which errors are on.
  const double u = rng.uniform();
  const TimeNs offset = static_cast<TimeNs>(std::llround((2.0 * u - 1.0) * c.offset_ms * 1e6));
  const Eigen::Vector3d bias0 = rng.normal3() * c.bias_dps;
  if (draw != nullptr) {
    draw->offset_ns = offset;
    draw->initial_bias_dps = bias0;
  }
  std::vector<GyroSample> out(gyro.begin(), gyro.end());
  Eigen::Vector3d bias = bias0 * kRad;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3d walk = rng.normal3();
    const Eigen::Vector3d noise = rng.normal3();
    if (i > 0) {
      const double dt = static_cast<double>(gyro[i].t_ns - gyro[i - 1].t_ns) * 1e-9;
      bias += walk * (c.bias_walk_dps * kRad * std::sqrt(std::max(0.0, dt)));
    }
    out[i].t_ns = gyro[i].t_ns + offset;
    out[i].omega = gyro[i].omega + bias + noise * (c.noise_dps * kRad);
  }
  return out;
}

std::vector<GyroSample> rates_of(const OrientationTrack& track) {
  const std::span<const TimedQuat> s = track.samples();
  std::vector<GyroSample> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    out[i].t_ns = s[i].t_ns;
    if (i == 0) {
      continue;
    }
    // q_i = Δq* ⊗ q_{i−1}  ⇒  Δq = q_{i−1} ⊗ q_i*.
    const Quat d = canonical(normalized(s[i - 1].q * conjugate(s[i].q)));
    const Eigen::Vector3d v(d.x, d.y, d.z);
    const double sn = v.norm();
    const double dt = static_cast<double>(s[i].t_ns - s[i - 1].t_ns) * 1e-9;
    if (sn > 0.0) {
      const double theta = 2.0 * std::atan2(sn, d.w);
      out[i].omega = v * (theta / sn / dt);
    }
  }
  return out;
}

OrientationTrack corrupted_track(const OrientationTrack& truth, const GyroCorruption& c,
                                 std::uint64_t stream, CorruptionDraw* draw) {
  if (truth.empty()) {
    return truth;
  }
  const std::vector<GyroSample> measured = corrupt_gyro(rates_of(truth), c, stream, draw);
  return OrientationTrack(integrate_gyro(measured, truth.samples().front().q));
}

Quat viewed_camera(const Quat& virtual_pose, const Quat& measured, const Quat& truth) {
  return normalized(virtual_pose * conjugate(measured) * truth);
}

std::uint64_t stream_of(const std::string& name) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const unsigned char ch : name) {
    h = (h ^ ch) * 0x100000001B3ULL;
  }
  return h;
}

std::vector<CorruptionDraw> corrupt_measured_tracks(std::vector<TrainSequence>& data,
                                                    const GyroCorruption& c) {
  std::vector<CorruptionDraw> draws(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    data[i].measured = corrupted_track(data[i].real, c, i, &draws[i]);
  }
  return draws;
}

}  // namespace dvs::core::training
