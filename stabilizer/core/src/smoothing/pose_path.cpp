#include "dvs/core/smoothing/pose_path.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dvs::core::smoothing {

Eigen::Vector3d rotation_log(const Quat& q_in) {
  const Quat q = canonical(normalized(q_in));
  const Eigen::Vector3d v(q.x, q.y, q.z);
  const double s = v.norm();
  if (s < 1e-12) {
    return 2.0 * v;
  }
  return v * (2.0 * std::atan2(s, q.w) / s);
}

Quat rotation_exp(const Eigen::Vector3d& v) {
  return Quat::from_axis_angle(v, v.norm());
}

namespace {
Quat shortest_slerp(const Quat& a, Quat b, double u) {
  if (a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w < 0.0) {
    b = {-b.x, -b.y, -b.z, -b.w};
  }
  // a ⊗ exp(u log(a* ⊗ b)) is slerp; composing on the left keeps the world->camera convention.
  const Eigen::Vector3d d = rotation_log(b * conjugate(a));
  return normalized(rotation_exp(u * d) * a);
}
}  // namespace

Quat PosePath::at(TimeNs t) const {
  if (t_ns.empty()) {
    throw std::logic_error("PosePath::at on an empty path");
  }
  if (t <= t_ns.front()) {
    return q.front();
  }
  if (t >= t_ns.back()) {
    return q.back();
  }
  const auto it = std::upper_bound(t_ns.begin(), t_ns.end(), t);
  const auto i = static_cast<std::size_t>(it - t_ns.begin());
  const double u =
      static_cast<double>(t - t_ns[i - 1]) / static_cast<double>(t_ns[i] - t_ns[i - 1]);
  return shortest_slerp(q[i - 1], q[i], u);
}

void PosePath::push_back(TimeNs t, const Quat& orientation) {
  if (!t_ns.empty() && t <= t_ns.back()) {
    throw std::invalid_argument("PosePath: time " + std::to_string(t) + " does not follow " +
                                std::to_string(t_ns.back()));
  }
  t_ns.push_back(t);
  q.push_back(orientation);
}

namespace {
[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& what) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + what);
}

template <typename T>
T parse_number(const std::string& field, const std::string& file, std::size_t line) {
  T value{};
  const char* b = field.data();
  const char* e = field.data() + field.size();
  while (b < e && (*b == ' ' || *b == '\t')) {
    ++b;
  }
  while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) {
    --e;
  }
  const auto r = std::from_chars(b, e, value);
  if (r.ec != std::errc() || r.ptr != e) {
    fail(file, line, "expected a number, got '" + field + "'");
  }
  return value;
}
}  // namespace

PosePath read_pose_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot open pose CSV");
  }
  PosePath out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line == "\r" || line[0] == '#') {
      continue;
    }
    if (line.rfind("t_ns", 0) == 0) {
      continue;  // header
    }
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) {
      fields.push_back(f);
    }
    if (fields.size() != 5) {
      fail(path, n, "expected 5 columns t_ns,qx,qy,qz,qw, got " + std::to_string(fields.size()));
    }
    const auto t = parse_number<TimeNs>(fields[0], path, n);
    Quat q{parse_number<double>(fields[1], path, n), parse_number<double>(fields[2], path, n),
           parse_number<double>(fields[3], path, n), parse_number<double>(fields[4], path, n)};
    const double qn = norm(q);
    if (!(std::abs(qn - 1.0) < 1e-3)) {
      fail(path, n, "quaternion is not unit length (norm " + std::to_string(qn) + ")");
    }
    if (!out.empty() && t <= out.t_ns.back()) {
      fail(path, n, "time " + std::to_string(t) + " does not increase");
    }
    out.push_back(t, normalized(q));
  }
  if (out.empty()) {
    throw std::runtime_error(path + ": pose CSV holds no samples");
  }
  return out;
}

void write_pose_csv(const std::string& path, const PosePath& p, Overwrite policy) {
  std::string out = "t_ns,qx,qy,qz,qw\n";
  char buf[160];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%lld,%.12f,%.12f,%.12f,%.12f\n",
                  static_cast<long long>(p.t_ns[i]), p.q[i].x, p.q[i].y, p.q[i].z, p.q[i].w);
    out += buf;
  }
  write_file_safely(path, out, policy);
}

}  // namespace dvs::core::smoothing
