#include "dvs/video/flow_luma.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace dvs::video {

namespace {

void check(const cv::Mat& y, LumaFormat f, cv::Size size) {
  if (f.bits < 8 || f.bits > 16) {
    throw std::invalid_argument("flow_luma: " + std::to_string(f.bits) + "-bit samples");
  }
  if (y.empty() || y.channels() != 1 || y.depth() != (f.bits > 8 ? CV_16U : CV_8U)) {
    throw std::invalid_argument("flow_luma: expected a " +
                                std::string(f.bits > 8 ? "CV_16UC1" : "CV_8UC1") + " luma plane");
  }
  if (size.width < 1 || size.height < 1) {
    throw std::invalid_argument("flow_luma: cannot scale " + std::to_string(y.cols) + "x" +
                                std::to_string(y.rows) + " to " + std::to_string(size.width) + "x" +
                                std::to_string(size.height));
  }
}

// The one formula both forms use: a block's sample sum (of `n` samples) as 8-bit full-range gray.
std::uint8_t to_gray(double sum, int n, LumaFormat f) {
  const double unit = static_cast<double>(1 << (f.bits - 8));
  const double black = f.full_range ? 0.0 : 16.0 * unit;
  const double white = f.full_range ? 255.0 * unit : 235.0 * unit;
  const double v = (sum / n - black) * 255.0 / (white - black);
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

template <typename T>
void box_kernel(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  const int kx = y.cols / size.width;
  const int ky = y.rows / size.height;
  const int n = kx * ky;
  const int max_sample = (1 << f.bits) - 1;
  // Every possible block sum has its gray value in a table: one lookup per output pixel.
  std::vector<std::uint8_t> lut(static_cast<std::size_t>(n) * max_sample + 1);
  for (std::size_t s = 0; s < lut.size(); ++s) {
    lut[s] = to_gray(static_cast<double>(s), n, f);
  }
  std::vector<std::uint32_t> acc(static_cast<std::size_t>(size.width));
  for (int oy = 0; oy < size.height; ++oy) {
    std::fill(acc.begin(), acc.end(), 0u);
    for (int r = 0; r < ky; ++r) {
      const T* p = y.ptr<T>(oy * ky + r);
      if (kx == 4) {
        // The common case (1080p to 480x270): a fixed trip count the compiler unrolls.
        for (int ox = 0; ox < size.width; ++ox, p += 4) {
          acc[ox] +=
              static_cast<std::uint32_t>(p[0] + p[1]) + static_cast<std::uint32_t>(p[2] + p[3]);
        }
      } else {
        for (int ox = 0; ox < size.width; ++ox, p += kx) {
          std::uint32_t s = 0;
          for (int i = 0; i < kx; ++i) {
            s += p[i];
          }
          acc[ox] += s;
        }
      }
    }
    auto* out = gray.ptr<std::uint8_t>(oy);
    for (int ox = 0; ox < size.width; ++ox) {
      // 10-bit samples in 16-bit words: a corrupt sample above the depth must not index past.
      out[ox] = lut[std::min<std::size_t>(acc[ox], lut.size() - 1)];
    }
  }
}

bool divides(const cv::Mat& y, cv::Size size) {
  return y.cols >= size.width && y.rows >= size.height && y.cols % size.width == 0 &&
         y.rows % size.height == 0;
}

}  // namespace

void flow_luma(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  check(y, f, size);
  gray.create(size, CV_8UC1);
  if (divides(y, size)) {
    if (f.bits > 8) {
      box_kernel<std::uint16_t>(y, f, size, gray);
    } else {
      box_kernel<std::uint8_t>(y, f, size, gray);
    }
    return;
  }
  // Uneven blocks (or a larger size): OpenCV's area filter (rounded to the plane's depth; linear
  // when it enlarges), then the level map.
  cv::Mat small;
  cv::resize(y, small, size, 0, 0, cv::INTER_AREA);
  if (f.bits > 8) {
    box_kernel<std::uint16_t>(small, f, size, gray);
  } else {
    box_kernel<std::uint8_t>(small, f, size, gray);
  }
}

void flow_luma_reference(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  check(y, f, size);
  if (!divides(y, size)) {
    throw std::invalid_argument("flow_luma_reference: the size must divide the plane");
  }
  const int kx = y.cols / size.width;
  const int ky = y.rows / size.height;
  gray.create(size, CV_8UC1);
  for (int oy = 0; oy < size.height; ++oy) {
    for (int ox = 0; ox < size.width; ++ox) {
      double sum = 0.0;
      for (int r = 0; r < ky; ++r) {
        for (int c = 0; c < kx; ++c) {
          const int yy = oy * ky + r;
          const int xx = ox * kx + c;
          sum += f.bits > 8 ? y.at<std::uint16_t>(yy, xx) : y.at<std::uint8_t>(yy, xx);
        }
      }
      gray.at<std::uint8_t>(oy, ox) = to_gray(sum, kx * ky, f);
    }
  }
}

}  // namespace dvs::video
