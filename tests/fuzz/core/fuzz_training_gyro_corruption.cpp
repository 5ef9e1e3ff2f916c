// Feeds arbitrary bytes to dvs_train's --gyro-corrupt spec parser. What parses must survive its
// own printer (to the printer's 6 significant digits; the seed exactly) and corrupt a short gyro
// into finite rates with strictly increasing stamps.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dvs/core/training/gyro_corruption.hpp"

namespace {
bool close(double a, double b) {
  return std::abs(a - b) <= 1e-5 * std::max(1.0, std::abs(a));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dvs::core;
  const std::string spec(reinterpret_cast<const char*>(data), size);
  training::GyroCorruption c;
  try {
    c = training::parse_gyro_corruption(spec);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const training::GyroCorruption again = training::parse_gyro_corruption(training::to_string(c));
  if (!close(c.noise_dps, again.noise_dps) || !close(c.bias_dps, again.bias_dps) ||
      !close(c.bias_walk_dps, again.bias_walk_dps) || !close(c.offset_ms, again.offset_ms) ||
      !close(c.probability, again.probability) || c.seed != again.seed) {
    __builtin_trap();
  }
  std::vector<GyroSample> gyro(20);
  for (std::size_t i = 0; i < gyro.size(); ++i) {
    gyro[i].t_ns = static_cast<TimeNs>(i) * 2'500'000;
    gyro[i].omega = Eigen::Vector3d(0.1, -0.2, 0.05) * static_cast<double>(i % 3);
  }
  const std::vector<GyroSample> out = training::corrupt_gyro(gyro, c, size);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].omega.allFinite() || (i > 0 && out[i].t_ns <= out[i - 1].t_ns)) {
      __builtin_trap();
    }
  }
  return 0;
}
