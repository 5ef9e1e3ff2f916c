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

// The one formula every form uses: a block's sample sum, over a total weight `n`, as 8-bit
// full-range gray. Area sums arrive scaled by integer weights (see axis_taps); the weighted sum
// and `n` are then exact integers in double, so the quotient (correctly rounded) is the same bits
// as the unweighted sum over the sample count whenever the blocks are whole.
std::uint8_t to_gray(double sum, double n, LumaFormat f) {
  const double unit = static_cast<double>(1 << (f.bits - 8));
  const double black = f.full_range ? 0.0 : 16.0 * unit;
  const double white = f.full_range ? 255.0 * unit : 235.0 * unit;
  const double v = (sum / n - black) * 255.0 / (white - black);
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// to_gray for integer weighted sums over a fixed total weight `n`, without its division and
// rounding per pixel: to_gray is monotonic in the sum, so the least sum that reaches each level
// (found once, by bisection on to_gray itself) turns a float estimate into the exact level.
class AreaGrayMap {
 public:
  AreaGrayMap(std::uint64_t max_sum, double n, LumaFormat f) {
    for (int g = 1; g <= 255; ++g) {
      std::uint64_t lo = 0, hi = max_sum + 1;  // the least sum with to_gray >= g is in [lo, hi]
      while (lo < hi) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        if (to_gray(static_cast<double>(mid), n, f) >= g) {
          hi = mid;
        } else {
          lo = mid + 1;
        }
      }
      least_[g] = lo;
    }
    least_[0] = 0;
    least_[256] = max_sum + 1;
    const double unit = static_cast<double>(1 << (f.bits - 8));
    black_ = f.full_range ? 0.0 : 16.0 * unit;
    const double white = f.full_range ? 255.0 * unit : 235.0 * unit;
    per_sum_ = 255.0 / ((white - black_) * n);
    black_ *= 255.0 / (white - black_);
  }
  std::uint8_t operator()(std::uint64_t sum) const {
    const double estimate = static_cast<double>(sum) * per_sum_ - black_ + 0.5;
    int g = static_cast<int>(std::clamp(estimate, 0.0, 255.0));
    while (g < 255 && sum >= least_[g + 1]) {
      ++g;
    }
    while (g > 0 && sum < least_[g]) {
      --g;
    }
    return static_cast<std::uint8_t>(g);
  }

 private:
  std::uint64_t least_[257];
  double black_ = 0.0, per_sum_ = 0.0;
};

// Exact-area weights along one axis in integer units: source sample i spans [i*dst, (i+1)*dst)
// and output j spans [j*src, (j+1)*src), so every overlap is an integer and an output's weights
// sum to `src`. Output j reads samples first[j] .. first[j] + count[j] - 1 with weights
// w[offset[j] ..].
struct AxisTaps {
  std::vector<int> first, count, offset;
  std::vector<std::uint32_t> w;
};

AxisTaps axis_taps(int src, int dst) {
  AxisTaps t;
  t.first.resize(static_cast<std::size_t>(dst));
  t.count.resize(static_cast<std::size_t>(dst));
  t.offset.resize(static_cast<std::size_t>(dst));
  for (int j = 0; j < dst; ++j) {
    const std::int64_t lo = static_cast<std::int64_t>(j) * src;
    const std::int64_t hi = lo + src;
    const auto first = static_cast<int>(lo / dst);
    const auto last = static_cast<int>((hi - 1) / dst);
    t.first[j] = first;
    t.count[j] = last - first + 1;
    t.offset[j] = static_cast<int>(t.w.size());
    for (int i = first; i <= last; ++i) {
      const std::int64_t a = std::max(lo, static_cast<std::int64_t>(i) * dst);
      const std::int64_t b = std::min(hi, static_cast<std::int64_t>(i + 1) * dst);
      t.w.push_back(static_cast<std::uint32_t>(b - a));
    }
  }
  return t;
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
    std::fill(acc.begin(), acc.end(), 0.0);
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

// Uneven blocks (e.g. 1080 rows to the 60x34 model's 272): each output pixel is the exact area
// mean, in integer weights, so it equals flow_luma_reference bit for bit. Rows are filtered
// across once each (a row shared by two outputs is kept), then weighted down the column.
template <typename T>
void area_kernel(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  const AxisTaps tx = axis_taps(y.cols, size.width);
  const AxisTaps ty = axis_taps(y.rows, size.height);
  const bool whole_x = y.cols % size.width == 0;
  const int kx = y.cols / size.width;
  // Whole horizontal blocks sum plainly; their common weight joins the vertical one.
  const double x_scale = whole_x ? static_cast<double>(size.width) : 1.0;
  const double n = static_cast<double>(y.cols) * static_cast<double>(y.rows);
  // Doubles hold these integer sums exactly (they stay far below 2^53: the plane's area times its
  // largest sample), and multiply-add faster than 64-bit integers without AVX-512.
  std::vector<double> across(static_cast<std::size_t>(size.width));
  std::vector<double> acc(static_cast<std::size_t>(size.width));
  const AreaGrayMap to_level(static_cast<std::uint64_t>(y.cols) *
                                 static_cast<std::uint64_t>(y.rows) *
                                 static_cast<std::uint64_t>((1 << f.bits) - 1),
                             n, f);
  int across_row = -1;
  auto filter_across = [&](int r) {
    if (r == across_row) {
      return;
    }
    across_row = r;
    const T* p = y.ptr<T>(r);
    if (whole_x && kx == 4) {
      // 1920 columns to 480: a fixed trip count the compiler unrolls.
      for (int ox = 0; ox < size.width; ++ox, p += 4) {
        across[ox] = static_cast<double>(static_cast<std::uint32_t>(p[0] + p[1]) +
                                         static_cast<std::uint32_t>(p[2] + p[3]));
      }
      return;
    }
    if (whole_x) {
      for (int ox = 0; ox < size.width; ++ox, p += kx) {
        std::uint32_t s = 0;
        for (int i = 0; i < kx; ++i) {
          s += p[i];
        }
        across[ox] = static_cast<double>(s);
      }
      return;
    }
    for (int ox = 0; ox < size.width; ++ox) {
      const T* q = p + tx.first[ox];
      const std::uint32_t* w = tx.w.data() + tx.offset[ox];
      std::uint64_t s = 0;
      for (int i = 0; i < tx.count[ox]; ++i) {
        s += static_cast<std::uint64_t>(w[i]) * q[i];
      }
      across[ox] = static_cast<double>(s);
    }
  };
  for (int oy = 0; oy < size.height; ++oy) {
    std::fill(acc.begin(), acc.end(), 0.0);
    for (int i = 0; i < ty.count[oy]; ++i) {
      filter_across(ty.first[oy] + i);
      const double wy = ty.w[static_cast<std::size_t>(ty.offset[oy] + i)] * x_scale;
      for (int ox = 0; ox < size.width; ++ox) {
        acc[ox] += wy * across[ox];
      }
    }
    auto* out = gray.ptr<std::uint8_t>(oy);
    for (int ox = 0; ox < size.width; ++ox) {
      out[ox] = to_level(static_cast<std::uint64_t>(acc[ox]));
    }
  }
}

bool shrinks(const cv::Mat& y, cv::Size size) {
  return y.cols >= size.width && y.rows >= size.height;
}

bool divides(const cv::Mat& y, cv::Size size) {
  return y.cols >= size.width && y.rows >= size.height && y.cols % size.width == 0 &&
         y.rows % size.height == 0;
}

}  // namespace

void flow_luma(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  check(y, f, size);
  gray.create(size, CV_8UC1);
  // Runs kernel(plane, sample) with the plane's sample type (a value of it picks the type).
  auto at_depth = [&](const cv::Mat& plane, auto kernel) {
    if (f.bits > 8) {
      kernel(plane, std::uint16_t{});
    } else {
      kernel(plane, std::uint8_t{});
    }
  };
  auto box = [&](const cv::Mat& plane, auto sample) {
    box_kernel<decltype(sample)>(plane, f, size, gray);
  };
  if (divides(y, size)) {
    at_depth(y, box);
    return;
  }
  if (shrinks(y, size)) {
    at_depth(y, [&](const cv::Mat& plane, auto sample) {
      area_kernel<decltype(sample)>(plane, f, size, gray);
    });
    return;
  }
  // A size larger than the plane in some axis: OpenCV's resize (linear where it enlarges),
  // rounded to the plane's depth, then the level map.
  cv::Mat scaled;
  cv::resize(y, scaled, size, 0, 0, cv::INTER_AREA);
  at_depth(scaled, box);
}

void flow_luma_reference(const cv::Mat& y, LumaFormat f, cv::Size size, cv::Mat& gray) {
  check(y, f, size);
  if (!shrinks(y, size)) {
    throw std::invalid_argument("flow_luma_reference: the size must not exceed the plane");
  }
  gray.create(size, CV_8UC1);
  // Every sample's overlap with the output pixel, in the integer units of axis_taps, computed
  // here from the spans directly.
  const std::int64_t sw = y.cols, sh = y.rows, dw = size.width, dh = size.height;
  auto overlap = [](std::int64_t i, std::int64_t j, std::int64_t src, std::int64_t dst) {
    return std::max<std::int64_t>(
        0, std::min((i + 1) * dst, (j + 1) * src) - std::max(i * dst, j * src));
  };
  for (int oy = 0; oy < size.height; ++oy) {
    for (int ox = 0; ox < size.width; ++ox) {
      double sum = 0.0;
      // The samples whose spans meet the output's; overlap() is zero at any it does not meet.
      const auto y_end = static_cast<int>(((oy + 1) * sh + dh - 1) / dh);
      const auto x_end = static_cast<int>(((ox + 1) * sw + dw - 1) / dw);
      for (auto yy = static_cast<int>(oy * sh / dh); yy < y_end; ++yy) {
        const std::int64_t wy = overlap(yy, oy, sh, dh);
        for (auto xx = static_cast<int>(ox * sw / dw); xx < x_end; ++xx) {
          const std::int64_t wx = overlap(xx, ox, sw, dw);
          const double s = f.bits > 8 ? y.at<std::uint16_t>(yy, xx) : y.at<std::uint8_t>(yy, xx);
          sum += static_cast<double>(wx * wy) * s;
        }
      }
      gray.at<std::uint8_t>(oy, ox) = to_gray(sum, static_cast<double>(sw * sh), f);
    }
  }
}

}  // namespace dvs::video
