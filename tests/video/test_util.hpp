#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

namespace dvs::video::testing {

// A per-run scratch folder under the system temp dir.
inline std::filesystem::path scratch(const std::string& suite) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("dvs_" + suite + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Smooth random texture (blurred noise plus a few shapes): corners and gradients everywhere.
inline cv::Mat textured_image(cv::Size size, unsigned seed, int channels = 3) {
  cv::Mat noise(size, CV_8UC(channels));
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat out;
  cv::GaussianBlur(noise, out, {0, 0}, 2.0);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  for (int i = 0; i < 25; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    cv::circle(out, c, rng.uniform(3, size.height / 6), cv::Scalar::all(rng.uniform(0, 255)), -1);
  }
  return out;
}

}  // namespace dvs::video::testing
