#include "dvs/core/sync/time_sync.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/sensors/axis_map.hpp"

namespace dvs::core {
namespace {

// One correspondence with everything the cost needs precomputed. Times are parametrized about
// the frame's centre row, so changing the readout barely moves the best offset (they would
// otherwise be strongly correlated).
struct SyncPoint {
  double row_a = 0.0;  // y / H - 1/2
  double row_b = 0.0;
  TimeNs start_a = 0;
  TimeNs start_b = 0;
  TimeNs frame_readout_a = 0;
  TimeNs frame_readout_b = 0;
  Eigen::Vector3d ray_a;  // K^-1 (x_a, 1)
  Eigen::Vector2d b;
};

class SyncEvaluator {
 public:
  SyncEvaluator(const SyncProblem& p, const SyncOptions& o)
      : track_(OrientationTrack::from_gyro(p.gyro)),
        negated_track_(OrientationTrack::from_gyro(negated(p.gyro))),
        options_(o) {
    const Intrinsics& k = p.intrinsics;
    if (!(k.fx > 0 && k.fy > 0) || k.height <= 0) {
      throw std::invalid_argument("time sync: intrinsics need fx, fy > 0 and a height");
    }
    K_ << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
    const Eigen::Matrix3d Kinv = K_.inverse();
    for (const auto& pair : p.pairs) {
      if (pair.frame_a >= p.frames.size() || pair.frame_b >= p.frames.size()) {
        throw std::invalid_argument("time sync: a pair names a frame index out of range");
      }
      const FrameTiming& fa = p.frames[pair.frame_a];
      const FrameTiming& fb = p.frames[pair.frame_b];
      const std::size_t n = pair.points.size();
      const std::size_t coarse = std::max<std::size_t>(1, o.coarse_points_per_pair);
      const std::size_t stride = n > coarse ? (n + coarse - 1) / coarse : 1;
      for (std::size_t i = 0; i < n; ++i) {
        const PointMatch& m = pair.points[i];
        SyncPoint s;
        s.start_a = fa.t_start_ns;
        s.start_b = fb.t_start_ns;
        s.frame_readout_a = fa.readout_ns;
        s.frame_readout_b = fb.readout_ns;
        s.row_a = m.read_row_a.value_or(m.a.y()) / k.height - 0.5;
        s.row_b = m.read_row_b.value_or(m.b.y()) / k.height - 0.5;
        s.ray_a = Kinv * Eigen::Vector3d(m.a.x(), m.a.y(), 1.0);
        s.b = m.b;
        if (i % stride == 0) {
          coarse_.push_back(points_.size());
        }
        points_.push_back(s);
      }
    }
    if (points_.empty()) {
      throw std::invalid_argument("time sync: no point correspondences");
    }
    if (track_.empty()) {
      throw std::invalid_argument("time sync: no gyro samples");
    }
  }

  std::size_t size() const { return points_.size(); }
  const std::vector<std::size_t>& coarse() const { return coarse_; }

  // Gyro times of a point for centre-row offset c and readout r (r < 0: the frame's own):
  // t = t_start + c + r (y/H - 1/2), i.e. offset = c - r/2.
  std::pair<TimeNs, TimeNs> times(const SyncPoint& s, double c, double r) const {
    const double ra = r < 0 ? static_cast<double>(s.frame_readout_a) : r;
    const double rb = r < 0 ? static_cast<double>(s.frame_readout_b) : r;
    const double ta = static_cast<double>(s.start_a) + c + ra * s.row_a;
    const double tb = static_cast<double>(s.start_b) + c + rb * s.row_b;
    return {std::llround(ta), std::llround(tb)};
  }

  // The rotation in device axes from t_a to t_b, integrated from +omega, or from -omega for a
  // reflection map: for det M = -1, M [v]x M^T = -[M v]x, so integrating M omega equals
  // conjugating the integral of -omega by M (and +omega for det M = +1).
  Eigen::Matrix3d device_rotation(const SyncPoint& s, double c, double r, bool reflected) const {
    const auto [ta, tb] = times(s, c, r);
    return to_rotation_matrix((reflected ? negated_track_ : track_).relative(ta, tb).q);
  }

  // R_image = M R_dev M^T, equal to integrating the mapped rates M omega directly.
  Eigen::Matrix3d image_rotation(const SyncPoint& s, double c, double r,
                                 const Eigen::Matrix3d& M) const {
    return M * device_rotation(s, c, r, M.determinant() < 0) * M.transpose();
  }

  static double projected_error(const Eigen::Vector3d& p, const Eigen::Vector2d& b) {
    if (!(p.z() > 1e-9)) {
      return 1e6;  // behind the camera: as wrong as it gets
    }
    return (p.head<2>() / p.z() - b).norm();
  }

  double residual(const SyncPoint& s, const Eigen::Matrix3d& R_image) const {
    return projected_error(K_ * (R_image * s.ray_a), s.b);
  }

  std::vector<double> residuals(double c, double r, const Eigen::Matrix3d& M) const {
    std::vector<double> out;
    out.reserve(points_.size());
    for (const SyncPoint& s : points_) {
      out.push_back(residual(s, image_rotation(s, c, r, M)));
    }
    return out;
  }

  // |x_a - x_b|: how far the points moved, the error of assuming no rotation.
  std::vector<double> still_residuals() const {
    std::vector<double> out;
    for (const SyncPoint& s : points_) {
      out.push_back(residual(s, Eigen::Matrix3d::Identity()));
    }
    return out;
  }

  double cost_of(std::vector<double> res) const {
    const double d = options_.huber_px;
    std::size_t keep = static_cast<std::size_t>(std::ceil(options_.trim_fraction * res.size()));
    keep = std::clamp<std::size_t>(keep, 1, res.size());
    std::nth_element(res.begin(), res.begin() + static_cast<std::ptrdiff_t>(keep - 1), res.end());
    double sum = 0.0;
    for (std::size_t i = 0; i < keep; ++i) {
      const double e = res[i];
      sum += e <= d ? 0.5 * e * e : d * (e - 0.5 * d);
    }
    return sum / static_cast<double>(keep);
  }

  double cost(double c, double r, const Eigen::Matrix3d& M) const {
    return cost_of(residuals(c, r, M));
  }

  // Coarse costs for every map at one offset: the device rotations are shared by all maps.
  std::vector<double> coarse_costs(double c, double r,
                                   const std::vector<Eigen::Matrix3d>& maps) const {
    bool any_reflection = false;
    for (const Eigen::Matrix3d& M : maps) {
      any_reflection = any_reflection || M.determinant() < 0;
    }
    std::vector<Eigen::Matrix3d> rot;
    std::vector<Eigen::Matrix3d> rot_reflected;
    for (const std::size_t i : coarse_) {
      rot.push_back(device_rotation(points_[i], c, r, false));
      if (any_reflection) {
        rot_reflected.push_back(device_rotation(points_[i], c, r, true));
      }
    }
    std::vector<double> out;
    std::vector<double> res(coarse_.size());
    for (const Eigen::Matrix3d& M : maps) {
      const auto& R = M.determinant() < 0 ? rot_reflected : rot;
      const Eigen::Matrix3d KM = K_ * M;
      for (std::size_t k = 0; k < coarse_.size(); ++k) {
        // K M R M^T ray as matrix-vector products: the hot loop of the whole search.
        const SyncPoint& s = points_[coarse_[k]];
        res[k] = projected_error(KM * (R[k] * (M.transpose() * s.ray_a)), s.b);
      }
      out.push_back(cost_of(res));
    }
    return out;
  }

  const std::vector<SyncPoint>& points() const { return points_; }
  // The readout that converts between offset and centre offset: r, or the first frame's own.
  double half_readout(double r) const {
    return 0.5 * (r < 0 ? static_cast<double>(points_.front().frame_readout_a) : r);
  }

 private:
  static std::vector<GyroSample> negated(std::vector<GyroSample> g) {
    for (GyroSample& s : g) {
      s.omega = -s.omega;
    }
    return g;
  }

  OrientationTrack track_;
  OrientationTrack negated_track_;
  SyncOptions options_;
  Eigen::Matrix3d K_;
  std::vector<SyncPoint> points_;
  std::vector<std::size_t> coarse_;
};

std::vector<Eigen::Matrix3d> candidate_maps(const SyncOptions& o) {
  std::vector<Eigen::Matrix3d> maps;
  if (o.axis_search == AxisSearch::kFixed) {
    maps.push_back(o.axis_map);
  } else {
    const auto all = all_axis_maps();
    const std::size_t n = o.axis_search == AxisSearch::kProper24 ? 24 : 48;
    maps.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return maps;
}

void check_options(const SyncOptions& o) {
  if (o.offset_max_ns < o.offset_min_ns || o.coarse_step_ns <= 0 || o.offset_tolerance_ns <= 0) {
    throw std::invalid_argument("time sync: need offset_min <= offset_max and positive steps");
  }
  if ((o.offset_max_ns - o.offset_min_ns) / o.coarse_step_ns > 100000) {
    throw std::invalid_argument("time sync: more than 100000 coarse offsets; raise the step");
  }
  if (o.estimate_readout && (o.readout_min_ns < 0 || o.readout_max_ns < o.readout_min_ns ||
                             o.readout_tolerance_ns <= 0)) {
    throw std::invalid_argument("time sync: need 0 <= readout_min <= readout_max");
  }
  if (!(o.trim_fraction > 0.0 && o.trim_fraction <= 1.0) || !(o.huber_px > 0.0)) {
    throw std::invalid_argument("time sync: trim_fraction in (0, 1] and huber_px > 0");
  }
}

}  // namespace

double golden_section_minimize(const std::function<double(double)>& f, double lo, double hi,
                               double tol) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo;
  double b = hi;
  double x1 = b - g * (b - a);
  double x2 = a + g * (b - a);
  double f1 = f(x1);
  double f2 = f(x2);
  double best_x = f1 <= f2 ? x1 : x2;
  double best_f = std::min(f1, f2);
  while (b - a > tol) {
    if (f1 <= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f(x1);
      if (f1 < best_f) {
        best_f = f1;
        best_x = x1;
      }
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f(x2);
      if (f2 < best_f) {
        best_f = f2;
        best_x = x2;
      }
    }
  }
  return best_x;
}

double median_of(std::vector<double> v) {
  if (v.empty()) {
    return 0.0;
  }
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), mid));
  }
  return m;
}

std::vector<double> sync_residuals(const SyncProblem& problem, TimeNs offset_ns, TimeNs readout_ns,
                                   const Eigen::Matrix3d& axis_map) {
  SyncOptions o;
  o.coarse_points_per_pair = 1;
  const SyncEvaluator ev(problem, o);
  std::vector<double> out;
  for (const SyncPoint& s : ev.points()) {
    const double r = static_cast<double>(readout_ns);
    const double c = static_cast<double>(offset_ns) + ev.half_readout(r);
    out.push_back(ev.residual(s, ev.image_rotation(s, c, r, axis_map)));
  }
  return out;
}

SyncResult estimate_time_sync(const SyncProblem& problem, const SyncOptions& options) {
  check_options(options);
  const SyncEvaluator ev(problem, options);
  const std::vector<Eigen::Matrix3d> maps = candidate_maps(options);
  SyncResult result;
  result.points_used = ev.size();

  double readout = static_cast<double>(options.readout_ns);
  if (options.estimate_readout && readout < 0) {
    readout = 0.5 * static_cast<double>(options.readout_min_ns + options.readout_max_ns);
  }
  // Offsets are searched as offsets c of the centre row (offset = c - readout/2), so a change of
  // readout barely moves the best c. The search range applies to c.
  const double c0 = ev.half_readout(readout);  // offset 0
  result.median_px_initial = median_of(ev.residuals(c0, readout, options.axis_map));
  result.median_px_no_rotation = median_of(ev.still_residuals());

  // Coarse grid over offset, every candidate map at every offset.
  std::vector<double> best_cost(maps.size(), std::numeric_limits<double>::infinity());
  std::vector<double> best_offset(maps.size(), 0.0);
  TimeNs last_grid_point = options.offset_min_ns;
  for (TimeNs c = options.offset_min_ns; c <= options.offset_max_ns; c += options.coarse_step_ns) {
    last_grid_point = c;
    const auto costs = ev.coarse_costs(static_cast<double>(c), readout, maps);
    for (std::size_t m = 0; m < maps.size(); ++m) {
      if (costs[m] < best_cost[m]) {
        best_cost[m] = costs[m];
        best_offset[m] = static_cast<double>(c);
      }
    }
  }
  const std::size_t m = static_cast<std::size_t>(
      std::min_element(best_cost.begin(), best_cost.end()) - best_cost.begin());
  result.axis_map_costs = best_cost;
  result.offset_at_search_edge = best_offset[m] == static_cast<double>(options.offset_min_ns) ||
                                 (best_offset[m] == static_cast<double>(last_grid_point) &&
                                  last_grid_point > options.offset_min_ns);
  const Eigen::Matrix3d M = maps[m];
  const double step = static_cast<double>(options.coarse_step_ns);

  const auto refine_offset = [&](double centre, double r) {
    return golden_section_minimize([&](double c) { return ev.cost(c, r, M); }, centre - step,
                                   centre + step, static_cast<double>(options.offset_tolerance_ns));
  };
  double c = refine_offset(best_offset[m], readout);
  if (options.estimate_readout) {
    // Coordinate descent; the centre-row parametrization keeps the two nearly independent.
    for (int round = 0; round < 4; ++round) {
      const double previous = readout;
      readout = golden_section_minimize([&](double r) { return ev.cost(c, r, M); },
                                        static_cast<double>(options.readout_min_ns),
                                        static_cast<double>(options.readout_max_ns),
                                        static_cast<double>(options.readout_tolerance_ns));
      c = refine_offset(c, readout);
      if (std::fabs(readout - previous) < static_cast<double>(options.readout_tolerance_ns)) {
        break;
      }
    }
  }
  result.axis_map = M;
  result.cost = ev.cost(c, readout, M);
  result.median_px = median_of(ev.residuals(c, readout, M));
  result.readout_ns = readout < 0 ? -1 : std::llround(readout);
  result.offset_ns = std::llround(c - ev.half_readout(readout));
  return result;
}

}  // namespace dvs::core
