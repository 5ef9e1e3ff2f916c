// The accelerometer convention (specific force in the camera frame, on the gyro's axes, pointing
// up at rest) held against a real recording that dvs did not write: an iPhone log from the
// Steady_Dataset (tests/data/real-gyro/README.md), read by dvs's .gcsv reader (the one
// open_recording uses).
//
// Two oracles, neither of them dvs code:
//  - rigid-body kinematics: a world-fixed vector seen from a turning body obeys df/dt = f x w,
//    so the accelerometer's slow direction must turn with the gyro, on the same axes and with
//    the gyro's sign;
//  - CoreMotion's fused attitude, logged by the phone beside the raw sensors, which says where
//    up was (the kinematics cannot tell up from down: f and -f obey the same law).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "dvs/core/horizon/gravity_estimator.hpp"
#include "dvs/core/motion/orientation_track.hpp"
#include "dvs/core/sensors/gcsv.hpp"

namespace dvs::core::horizon {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string data(const std::string& name) {
  return std::string(DVS_TEST_DATA_DIR) + "/real-gyro/" + name;
}

// Gaussian low-pass of a sampled vector signal (sigma in samples, edges renormalised).
std::vector<Eigen::Vector3d> low_pass(std::span<const Eigen::Vector3d> x, double sigma) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  for (int k = -radius; k <= radius; ++k) {
    kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  }
  const int n = static_cast<int>(x.size());
  std::vector<Eigen::Vector3d> y(n, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i) {
    double weight = 0.0;
    for (int k = -radius; k <= radius; ++k) {
      if (i + k >= 0 && i + k < n) {
        y[i] += kernel[k + radius] * x[i + k];
        weight += kernel[k + radius];
      }
    }
    y[i] /= weight;
  }
  return y;
}

struct KinematicFit {
  double relative_residual = 0.0;  // |df/dt - (f x (w - b))| / |df/dt|, over the whole excerpt
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
};

// How well `accel` (already mapped by some axis map) follows df/dt = f x (w - b), with the
// law's gain fixed at 1 (it is physics, not a fit) and only the gyro bias b fitted by least
// squares. Both signals are smoothed over 0.25 s first: hand tremor's linear acceleration is
// fast, the turning of gravity is slow.
KinematicFit fit_kinematics(const std::vector<GyroSample>& gyro,
                            const std::vector<Eigen::Vector3d>& accel) {
  const std::size_t n = gyro.size();
  const double dt = (gyro.back().t_ns - gyro.front().t_ns) * 1e-9 / static_cast<double>(n - 1);
  std::vector<Eigen::Vector3d> w(n);
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = gyro[i].omega;
  }
  const std::vector<Eigen::Vector3d> fs = low_pass(accel, 0.25 / dt);
  const std::vector<Eigen::Vector3d> ws = low_pass(w, 0.25 / dt);
  // Residual r = df/dt - f x w = -(f x b) = [f]x^T b ... solved as A b = r with A = -[f]x.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> dfdt(n, Eigen::Vector3d::Zero()), r(n, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> a(n, Eigen::Matrix3d::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double span_s = (gyro[i + 1].t_ns - gyro[i - 1].t_ns) * 1e-9;
    dfdt[i] = (fs[i + 1] - fs[i - 1]) / span_s;
    r[i] = dfdt[i] - fs[i].cross(ws[i]);
    Eigen::Matrix3d skew;
    skew << 0, -fs[i].z(), fs[i].y(), fs[i].z(), 0, -fs[i].x(), -fs[i].y(), fs[i].x(), 0;
    a[i] = -skew;  // -(f x b) = -[f]x b
    normal += a[i].transpose() * a[i];
    rhs += a[i].transpose() * r[i];
  }
  KinematicFit fit;
  // The bias along f does not turn f, so the system is near singular along it: least norm.
  fit.gyro_bias = normal.completeOrthogonalDecomposition().solve(rhs);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    num += (r[i] - a[i] * fit.gyro_bias).squaredNorm();
    den += dfdt[i].squaredNorm();
  }
  fit.relative_residual = std::sqrt(num / den);
  return fit;
}

std::vector<Eigen::Vector3d> mapped(const std::vector<Eigen::Vector3d>& v,
                                    const Eigen::Matrix3d& m) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(v.size());
  for (const Eigen::Vector3d& x : v) {
    out.push_back(m * x);
  }
  return out;
}

// The excerpt as another logger would write it: orientation `XYZ` (Gyroflow's axes up, left,
// back fed straight from the columns), so every column is a signed permutation of the stored
// camera-frame one: col1 = -c_y, col2 = -c_x, col3 = -c_z, for the gyro and the accelerometer.
std::string relabelled_xyz(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("orientation,", 0) == 0) {
      out += "orientation,XYZ\n";
      continue;
    }
    if (line.empty() || !(std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-')) {
      out += line + "\n";
      continue;
    }
    std::vector<std::string> f;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) {
      f.push_back(cell);
    }
    const auto neg = [](const std::string& v) { return v[0] == '-' ? v.substr(1) : "-" + v; };
    out += f[0] + "," + neg(f[2]) + "," + neg(f[1]) + "," + neg(f[3]) + "," + neg(f[5]) + "," +
           neg(f[4]) + "," + neg(f[6]) + "\n";
  }
  return out;
}

TEST(RealAccelerometer, TurnsWithTheGyroOnTheSameAxesAndWithItsSign) {
  const std::string path = data("steady_27_first12s.gcsv");
  for (const GcsvLog& rec : {read_gcsv(path), parse_gcsv_text(relabelled_xyz(path), "XYZ copy")}) {
    ASSERT_EQ(rec.accel.size(), rec.log.gyro.size());
    ASSERT_GT(rec.log.gyro.size(), 1000u);
    const KinematicFit as_read = fit_kinematics(rec.log.gyro, rec.accel);

    // Every other signed axis map of the accelerometer (46), against the gyro as read. -I obeys
    // the law exactly as well (it is linear in f); the second test settles up against down.
    std::array<int, 3> perm = {0, 1, 2};
    double best_other = 1e9;
    do {
      for (int signs = 0; signs < 8; ++signs) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        for (int row = 0; row < 3; ++row) {
          m(row, perm[row]) = (signs >> row & 1) ? -1.0 : 1.0;
        }
        if (m.isIdentity() || (-m).isIdentity()) {
          continue;
        }
        best_other = std::min(best_other,
                              fit_kinematics(rec.log.gyro, mapped(rec.accel, m)).relative_residual);
      }
    } while (std::next_permutation(perm.begin(), perm.end()));

    std::vector<GyroSample> negated = rec.log.gyro;
    for (GyroSample& g : negated) {
      g.omega = -g.omega;
    }
    const KinematicFit gyro_negated = fit_kinematics(negated, rec.accel);
    std::printf(
        "[real accel] %s, orientation %s: df/dt = f x (w - b) residual %.3f as read (bias %.4f "
        "%.4f %.4f rad/s), %.3f best other axis map, %.3f gyro negated\n",
        rec.meta.id.c_str(), rec.meta.orientation.c_str(), as_read.relative_residual,
        as_read.gyro_bias.x(), as_read.gyro_bias.y(), as_read.gyro_bias.z(), best_other,
        gyro_negated.relative_residual);
    // Measured: 0.267 as read, 0.716 for the best other map, 1.750 with the gyro negated.
    EXPECT_LT(as_read.relative_residual, 0.4);
    EXPECT_GT(best_other, 2.0 * as_read.relative_residual);
    EXPECT_GT(gyro_negated.relative_residual, 4.0 * as_read.relative_residual);
    // A raw phone gyro has a bias of a few hundredths of a rad/s; a fit far above that is wrong.
    EXPECT_LT(as_read.gyro_bias.norm(), 0.15);
  }
}

// CoreMotion's attitude quaternion (x, y, z, w) for the device relative to a reference frame
// with Z vertical up (motionAttitudeReferenceFrame 2), copied from the source CSV's
// motionQuaternion columns. It maps device vectors into that frame: the same file's
// motionGravity columns equal R(q)^T (0, 0, -1) to 1e-6, which pins the convention.
struct AttitudeRow {
  const char* file;
  int sample;  // 0-based row of the excerpt (= source row - 1)
  double x, y, z, w;
};

// World up in the camera frame from CoreMotion's attitude: R(q)^T e_z in device axes, then the
// device-to-camera map the data README documents (camera = (-dev_y, -dev_x, -dev_z)).
Eigen::Vector3d coremotion_up_in_camera(const AttitudeRow& row) {
  const Eigen::Quaterniond q(row.w, row.x, row.y, row.z);
  const Eigen::Vector3d up_device =
      q.normalized().toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
  return {-up_device.y(), -up_device.x(), -up_device.z()};
}

TEST(RealAccelerometer, PointsUpWhereCoreMotionsAttitudeSaysUpIs) {
  // Two holds: landscape with the image upside down (27: up is image-down, +y) and lying face
  // down with the back camera to the sky (28: up is the optical axis, +z).
  for (const AttitudeRow& row :
       {AttitudeRow{"steady_27_first12s.gcsv", 23, 0.4901119841458054, 0.4366161625612737,
                    -0.5315716912803057, 0.535339330000679},
        AttitudeRow{"steady_28_first1s.gcsv", 22, 0.7549046688822126, 0.6553147838755226,
                    0.002963049339545566, -0.02593593027050314}}) {
    const GcsvLog rec = read_gcsv(data(row.file));
    ASSERT_GT(rec.accel.size(), static_cast<std::size_t>(row.sample));
    const OrientationTrack track = OrientationTrack::from_gyro(rec.log.gyro);
    GravityEstimator estimator;
    Quat q_at_row = Quat::identity();
    for (int i = 0; i <= row.sample; ++i) {
      q_at_row = track.at(rec.log.gyro[i].t_ns).q;
      estimator.push({rec.log.gyro[i].t_ns, rec.accel[i]}, q_at_row);
    }
    ASSERT_TRUE(estimator.ready());
    const Eigen::Vector3d dvs_up =
        (to_rotation_matrix(q_at_row) * *estimator.up_world()).normalized();
    const Eigen::Vector3d truth = coremotion_up_in_camera(row);
    const double angle = std::acos(std::clamp(dvs_up.dot(truth), -1.0, 1.0));
    std::printf(
        "[real accel] %s: dvs up (%.3f %.3f %.3f), CoreMotion up (%.3f %.3f %.3f): %.2f deg\n",
        row.file, dvs_up.x(), dvs_up.y(), dvs_up.z(), truth.x(), truth.y(), truth.z(),
        angle / kDeg);
    // Hand tremor's linear acceleration tilts a 0.2 s estimate by a degree or so; the opposite
    // sign convention would be 180 degrees off, a wrong axis map tens of degrees.
    EXPECT_LT(angle / kDeg, 3.0) << row.file;
  }
}

}  // namespace
}  // namespace dvs::core::horizon
