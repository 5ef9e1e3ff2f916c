// Integer-only: compiled with -mgeneral-regs-only on aarch64. Include nothing that brings in
// floating point.
#include "dvs/core/fixed/fixed_lens.hpp"

#include "fixed_int128.hpp"

namespace dvs::core::fx {
namespace {

constexpr int kQ = 30;
constexpr std::int64_t kOne = std::int64_t{1} << kQ;
constexpr std::int64_t kNormalizedLimit = std::int64_t{1} << 40;  // 1024 focal lengths

// atan(2^-i) in Q.60, i = 0..40 (exact rational series, rounded).
constexpr std::int64_t kAtanQ60[] = {905502432259640355,
                                     534549298976576474,
                                     282441168888798124,
                                     143371547418228444,
                                     71963988336308046,
                                     36017075762092179,
                                     18012932708689205,
                                     9007016009513623,
                                     4503576721087964,
                                     2251796950380271,
                                     1125899548928887,
                                     562949908682076,
                                     281474971118251,
                                     140737487656277,
                                     70368744090283,
                                     35184372077909,
                                     17592186043051,
                                     8796093022037,
                                     4398046511083,
                                     2199023255549,
                                     1099511627776,
                                     549755813888,
                                     274877906944,
                                     137438953472,
                                     68719476736,
                                     34359738368,
                                     17179869184,
                                     8589934592,
                                     4294967296,
                                     2147483648,
                                     1073741824,
                                     536870912,
                                     268435456,
                                     134217728,
                                     67108864,
                                     33554432,
                                     16777216,
                                     8388608,
                                     4194304,
                                     2097152,
                                     1048576};
constexpr int kCordicSteps = 40;
// prod_{i<41} 1/sqrt(1 + 2^-2i) in Q.60: the rotation-mode start that makes the result unit.
constexpr std::int64_t kCordicGainQ60 = 700114967507363238;
constexpr std::int64_t kHalfPiQ60 = 1811004864519280711;
constexpr std::int64_t kHalfPiQ30 = 1686629713;
constexpr std::int64_t kPiQ30 = 3373259426;

int128 abs128(int128 v) {
  return v < 0 ? -v : v;
}

// Q.30 x Q.30 -> Q.30.
int128 mul(int128 a, int128 b) {
  return round_shift(a * b, kQ);
}

uint128 isqrt128(uint128 n) {
  uint128 result = 0;
  uint128 bit = uint128{1} << 126;
  while (bit > n) {
    bit >>= 2;
  }
  while (bit != 0) {
    if (n >= result + bit) {
      n -= result + bit;
      result = (result >> 1) + bit;
    } else {
      result >>= 1;
    }
    bit >>= 2;
  }
  return result;
}

// |(x, y)| for Q.30 components (rounded to nearest).
std::int64_t hypot_q30(int128 x, int128 y) {
  const uint128 n = static_cast<uint128>(x * x + y * y);
  const uint128 r = isqrt128(n);
  // Round: r or r + 1, whichever square is nearer n.
  return static_cast<std::int64_t>(n - r * r > r ? r + 1 : r);
}

// Fisheye theta_d(theta) and d theta_d / d theta, Q.30.
int128 theta_d(const FixedLens& lens, int128 theta, int128* derivative) {
  const auto& k = lens.coeffs;
  const int128 t2 = mul(theta, theta);
  int128 poly = k[3];
  poly = k[2] + mul(poly, t2);
  poly = k[1] + mul(poly, t2);
  poly = k[0] + mul(poly, t2);
  poly = kOne + mul(poly, t2);
  if (derivative) {
    int128 d = 9 * int128{k[3]};
    d = 7 * int128{k[2]} + mul(d, t2);
    d = 5 * int128{k[1]} + mul(d, t2);
    d = 3 * int128{k[0]} + mul(d, t2);
    *derivative = kOne + mul(d, t2);
  }
  return mul(theta, poly);
}

struct RadTan {
  int128 x, y;           // distorted
  int128 j00, j01, j11;  // Jacobian (symmetric off-diagonal), Q.30
};

RadTan radtan(const FixedLens& lens, int128 a, int128 b) {
  const auto& c = lens.coeffs;
  const int128 k1 = c[0], k2 = c[1], p1 = c[2], p2 = c[3], k3 = c[4];
  const int128 aa = mul(a, a), bb = mul(b, b), ab = mul(a, b);
  const int128 r2 = aa + bb;
  const int128 radial = kOne + mul(r2, k1 + mul(r2, k2 + mul(r2, k3)));
  const int128 dr = k1 + mul(r2, 2 * k2 + 3 * mul(k3, r2));  // d radial / d r2
  RadTan out;
  out.x = mul(a, radial) + 2 * mul(p1, ab) + mul(p2, r2 + 2 * aa);
  out.y = mul(b, radial) + mul(p1, r2 + 2 * bb) + 2 * mul(p2, ab);
  out.j00 = radial + 2 * mul(aa, dr) + 2 * mul(p1, b) + 6 * mul(p2, a);
  out.j01 = 2 * mul(ab, dr) + 2 * mul(p1, a) + 2 * mul(p2, b);
  out.j11 = radial + 2 * mul(bb, dr) + 6 * mul(p1, b) + 2 * mul(p2, a);
  return out;
}

// round_div for a denominator of either sign.
int128 signed_div(int128 num, int128 den) {
  return den < 0 ? round_div(-num, -den) : round_div(num, den);
}

bool within(int128 v) {
  return abs128(v) <= kNormalizedLimit;
}

}  // namespace

std::uint64_t fixed_isqrt(std::uint64_t hi, std::uint64_t lo) {
  return static_cast<std::uint64_t>(isqrt128((uint128{hi} << 64) | lo));
}

std::int64_t fixed_atan2(std::int64_t y, std::int64_t x) {
  if (x == 0 && y == 0) {
    return 0;
  }
  // Scale so the larger component sits in [2^57, 2^58): the steps' growth (x1.65) stays in int64
  // and the shifted-out bits are far below Q.30.
  int128 vx = x, vy = y;
  const int128 big = abs128(vx) > abs128(vy) ? abs128(vx) : abs128(vy);
  int up = 0, down = 0;
  while ((big << up) < (int128{1} << 57)) {
    ++up;
  }
  while ((big >> down) >= (int128{1} << 58)) {
    ++down;
  }
  vx = (vx << up) >> down;
  vy = (vy << up) >> down;
  // Into the right half-plane first (CORDIC converges for |angle| < 1.74 rad).
  std::int64_t angle = 0;  // Q.60
  if (vx < 0) {
    const int128 t = vx;
    if (vy >= 0) {
      vx = vy;
      vy = -t;
      angle = kHalfPiQ60;
    } else {
      vx = -vy;
      vy = t;
      angle = -kHalfPiQ60;
    }
  }
  auto cx = static_cast<std::int64_t>(vx), cy = static_cast<std::int64_t>(vy);
  for (int i = 0; i < kCordicSteps; ++i) {
    const std::int64_t dx = cy >> i, dy = cx >> i;
    if (cy > 0) {
      cx += dx;
      cy -= dy;
      angle += kAtanQ60[i];
    } else {
      cx -= dx;
      cy += dy;
      angle -= kAtanQ60[i];
    }
  }
  return static_cast<std::int64_t>(round_shift(angle, 30));
}

void fixed_sin_cos(std::int64_t angle, std::int64_t& sin_q30, std::int64_t& cos_q30) {
  // Reduce to [-pi/2, pi/2]: sin(a) = sin(pi - a), cos(a) = -cos(pi - a).
  bool flip_cos = false;
  if (angle > kHalfPiQ30) {
    angle = kPiQ30 - angle;
    flip_cos = true;
  } else if (angle < -kHalfPiQ30) {
    angle = -kPiQ30 - angle;
    flip_cos = true;
  }
  std::int64_t cx = kCordicGainQ60 >> 2, cy = 0;  // Q.58: growth to 1 stays in int64
  std::int64_t rest = static_cast<std::int64_t>(int128{angle} << 30);  // Q.60
  for (int i = 0; i < kCordicSteps; ++i) {
    const std::int64_t dx = cy >> i, dy = cx >> i;
    if (rest >= 0) {
      cx -= dx;
      cy += dy;
      rest -= kAtanQ60[i];
    } else {
      cx += dx;
      cy -= dy;
      rest += kAtanQ60[i];
    }
  }
  sin_q30 = static_cast<std::int64_t>(round_shift(cy, 28));
  cos_q30 = static_cast<std::int64_t>(round_shift(cx, 28));
  if (flip_cos) {
    cos_q30 = -cos_q30;
  }
}

bool fixed_distort_ray(const FixedLens& lens, std::int64_t x, std::int64_t y, std::int64_t z,
                       std::int64_t& xd, std::int64_t& yd) {
  if (lens.kind == FixedLensKind::kFisheye) {
    // Work on the ray scaled into Q.30-sized components (only its direction matters).
    const int128 rx = x, ry = y;
    const int128 r = hypot_q30(rx, ry);  // same scale as the components
    if (r == 0) {
      if (z <= 0) {
        return false;
      }
      xd = yd = 0;
      return true;
    }
    const std::int64_t theta = fixed_atan2(static_cast<std::int64_t>(r), z);
    if (theta > lens.valid_radius) {
      return false;
    }
    const int128 td = theta_d(lens, theta, nullptr);
    const int128 px = round_div(td * rx, r), py = round_div(td * ry, r);
    if (!within(px) || !within(py)) {
      return false;
    }
    xd = static_cast<std::int64_t>(px);
    yd = static_cast<std::int64_t>(py);
    return true;
  }
  if (z <= 0) {
    return false;
  }
  const int128 a = round_div(int128{x} << kQ, z), b = round_div(int128{y} << kQ, z);
  if (!within(a) || !within(b)) {
    return false;
  }
  if (lens.kind == FixedLensKind::kPinhole) {
    xd = static_cast<std::int64_t>(a);
    yd = static_cast<std::int64_t>(b);
    return true;
  }
  const int128 r2 = mul(a, a) + mul(b, b);
  if (r2 > mul(lens.valid_radius, lens.valid_radius)) {
    return false;
  }
  const RadTan d = radtan(lens, a, b);
  if (!within(d.x) || !within(d.y)) {
    return false;
  }
  xd = static_cast<std::int64_t>(d.x);
  yd = static_cast<std::int64_t>(d.y);
  return true;
}

FixedUnprojection fixed_undistort(const FixedLens& lens, std::int64_t xd, std::int64_t yd) {
  FixedUnprojection u;
  if (lens.kind == FixedLensKind::kPinhole) {
    u.x = xd;
    u.y = yd;
    u.converged = true;
    return u;
  }
  if (lens.kind == FixedLensKind::kFisheye) {
    const int128 rd = hypot_q30(xd, yd);
    if (rd == 0) {
      u.converged = true;
      return u;
    }
    int128 theta = rd < lens.valid_radius ? rd : int128{lens.valid_radius};
    for (int it = 0; it < lens.max_inverse_iterations; ++it) {
      int128 slope = 0;
      const int128 e = theta_d(lens, theta, &slope) - rd;
      if (abs128(e) <= lens.inverse_tolerance) {
        u.converged = true;
        break;
      }
      u.iterations = it + 1;
      if (slope <= 0) {
        break;
      }
      theta -= round_div(e << kQ, slope);
      theta = theta < 0 ? 0 : (theta > lens.valid_radius ? int128{lens.valid_radius} : theta);
    }
    if (!u.converged) {
      u.converged = abs128(theta_d(lens, theta, nullptr) - rd) <= lens.inverse_tolerance;
    }
    std::int64_t s = 0, c = 0;
    fixed_sin_cos(static_cast<std::int64_t>(theta), s, c);
    u.x = static_cast<std::int64_t>(round_div(int128{s} * xd, rd));
    u.y = static_cast<std::int64_t>(round_div(int128{s} * yd, rd));
    u.z = c;
    return u;
  }
  // Radial-tangential: Newton on distort(a, b) = (xd, yd), halving a step that does not lower
  // the squared residual.
  int128 a = xd, b = yd;
  RadTan d = radtan(lens, a, b);
  int128 e0 = d.x - xd, e1 = d.y - yd;
  const auto size = [](int128 v0, int128 v1) { return v0 * v0 + v1 * v1; };  // Q.60
  for (int it = 0; it < lens.max_inverse_iterations; ++it) {
    if (abs128(e0) <= lens.inverse_tolerance && abs128(e1) <= lens.inverse_tolerance) {
      break;
    }
    u.iterations = it + 1;
    const int128 det = d.j00 * d.j11 - d.j01 * d.j01;  // Q.60
    if (det == 0) {
      break;
    }
    // J^-1 e by Cramer's rule: Q.60 numerators shifted to Q.90 over the Q.60 determinant.
    const int128 step_a = signed_div((d.j11 * e0 - d.j01 * e1) << kQ, det);
    const int128 step_b = signed_div((d.j00 * e1 - d.j01 * e0) << kQ, det);
    bool improved = false;
    for (int h = 0; h < 30; ++h) {
      const int128 ca = a - (step_a >> h), cb = b - (step_b >> h);
      if (!within(ca) || !within(cb)) {
        continue;
      }
      const RadTan dc = radtan(lens, ca, cb);
      const int128 c0 = dc.x - xd, c1 = dc.y - yd;
      if (size(c0, c1) < size(e0, e1)) {
        a = ca;
        b = cb;
        d = dc;
        e0 = c0;
        e1 = c1;
        improved = true;
        break;
      }
    }
    if (!improved) {
      break;
    }
  }
  u.converged = abs128(e0) <= lens.inverse_tolerance && abs128(e1) <= lens.inverse_tolerance &&
                mul(a, a) + mul(b, b) <= mul(lens.valid_radius, lens.valid_radius);
  u.x = static_cast<std::int64_t>(a);
  u.y = static_cast<std::int64_t>(b);
  return u;
}

}  // namespace dvs::core::fx
