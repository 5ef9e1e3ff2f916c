// Lens models against OpenCV, dvs_synth through a lens (trace and accelerometer truth), and a
// fisheye clip stabilized through its lens vs assuming a pinhole.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dvs/core/horizon/gravity_estimator.hpp"
#include "dvs/core/lens/lens_profile.hpp"
#include "dvs/core/mesh/warp_mesh.hpp"
#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/mesh_render.hpp"
#include "dvs/video/synth/synth_clip.hpp"

namespace dvs::video {
namespace {

using core::LensModel;

const core::Intrinsics kCam{610.0, 607.0, 641.0, 358.0, 1280, 720};

std::vector<cv::Point3d> field_rays(double max_tan) {
  std::vector<cv::Point3d> out;
  for (int i = -6; i <= 6; ++i) {
    for (int j = -4; j <= 4; ++j) {
      out.emplace_back(max_tan * i / 6.0, 0.6 * max_tan * j / 4.0, 1.0);
    }
  }
  return out;
}

TEST(LensVsOpenCV, FisheyeProjectsAndUnprojectsAsCvFisheye) {
  const std::array<double, 4> d{0.052, -0.031, 0.012, -0.0021};
  const LensModel lens = LensModel::fisheye(kCam, d);
  const cv::Matx33d k(kCam.fx, 0, kCam.cx, 0, kCam.fy, kCam.cy, 0, 0, 1);
  const cv::Vec4d dist(d[0], d[1], d[2], d[3]);
  std::vector<cv::Point2d> normalized;
  for (const auto& r : field_rays(2.5))
    normalized.emplace_back(r.x, r.y);  // up to 68 degrees
  std::vector<cv::Point2d> pixels;
  cv::fisheye::distortPoints(normalized, pixels, k, dist);
  std::vector<cv::Point2d> back;
  cv::fisheye::undistortPoints(
      pixels, back, k, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-15));
  double worst_fwd = 0, worst_inv = 0;
  for (std::size_t i = 0; i < normalized.size(); ++i) {
    const auto px = lens.project({normalized[i].x, normalized[i].y, 1.0});
    ASSERT_TRUE(px);
    worst_fwd = std::max(worst_fwd, std::hypot(px->x() - pixels[i].x, px->y() - pixels[i].y));
    const core::Unprojection u = lens.unproject({pixels[i].x, pixels[i].y});
    ASSERT_TRUE(u.converged);
    worst_inv = std::max(worst_inv, std::hypot(u.ray.x() / u.ray.z() - back[i].x,
                                               u.ray.y() / u.ray.z() - back[i].y));
  }
  EXPECT_LT(worst_fwd, 1e-9);  // pixels
  EXPECT_LT(worst_inv, 1e-8);  // normalized units
}

TEST(LensVsOpenCV, RadialTangentialProjectsAsCvProjectPointsAndUndistortsAsCv) {
  const std::array<double, 5> d{0.095, -0.21, 0.0007, -0.0004, 0.12};
  const LensModel lens = LensModel::radial_tangential(kCam, d);
  const cv::Matx33d k(kCam.fx, 0, kCam.cx, 0, kCam.fy, kCam.cy, 0, 0, 1);
  const std::vector<double> dist(d.begin(), d.end());
  const auto rays = field_rays(0.9);
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, pixels);
  std::vector<cv::Point2d> back;
  cv::undistortPoints(
      pixels, back, k, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  double worst_fwd = 0, worst_inv = 0, worst_truth = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto px = lens.project({rays[i].x, rays[i].y, rays[i].z});
    ASSERT_TRUE(px);
    worst_fwd = std::max(worst_fwd, std::hypot(px->x() - pixels[i].x, px->y() - pixels[i].y));
    const core::Unprojection u = lens.unproject({pixels[i].x, pixels[i].y});
    ASSERT_TRUE(u.converged);
    const double ux = u.ray.x() / u.ray.z(), uy = u.ray.y() / u.ray.z();
    worst_inv = std::max(worst_inv, std::hypot(ux - back[i].x, uy - back[i].y));
    worst_truth = std::max(worst_truth, std::hypot(ux - rays[i].x, uy - rays[i].y));
  }
  EXPECT_LT(worst_fwd, 1e-9);
  // OpenCV's undistortPoints is a fixed-point iteration: it agrees to its own convergence, and
  // Newton's answer is the exact inverse (against the rays themselves).
  EXPECT_LT(worst_inv, 1e-6);
  EXPECT_LT(worst_truth, 1e-11);
}

TEST(LensOptions, UndistortToPinholeAndOptionValues) {
  const LensModel lens = LensModel::fisheye(kCam, {0.052, -0.031, 0.012, -0.0021});
  const Eigen::Vector3d ray(0.4, -0.25, 1.0);
  const Eigen::Vector2d px = *lens.project(ray);
  double x = px.x(), y = px.y();
  EXPECT_EQ(undistort_to_pinhole(lens, x, y), 0);
  EXPECT_NEAR(x, kCam.fx * 0.4 + kCam.cx, 1e-7);
  EXPECT_NEAR(y, kCam.fy * -0.25 + kCam.cy, 1e-7);
  EXPECT_EQ(lens_output_option("same"), core::LensOutput::kSameLens);
  EXPECT_THROW(lens_output_option("fisheye"), std::invalid_argument);
  EXPECT_NEAR(horizon_lock_option("2.5").roll_rad, 2.5 * M_PI / 180, 1e-15);
  EXPECT_EQ(horizon_lock_option("").roll_rad, 0.0);
  EXPECT_THROW(horizon_lock_option("90"), std::invalid_argument);
  EXPECT_THROW(horizon_lock_option("level"), std::invalid_argument);
  try {
    lens_option(std::string(DVS_TEST_DATA_DIR) + "/lens/action_cam_wide_4k.json", 640, 480);
    FAIL() << "a 4:3 video accepted for a 16:9 profile";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--lens"), std::string::npos) << e.what();
  }
}

cv::Mat scene() {
  const cv::Mat img =
      cv::imread(std::string(DVS_SOURCE_DIR) + "/tests/data/video/scene_800x600.jpg");
  if (img.empty())
    throw std::runtime_error("missing fixture tests/data/video/scene_800x600.jpg");
  return img;
}

// The action-camera fixture profile at the clip's size.
LensModel fixture_lens(int w, int h) {
  return core::read_lens_profile(std::string(DVS_TEST_DATA_DIR) + "/lens/action_cam_wide_4k.json")
      .lens_for_frame(w, h);
}

synth::SynthOptions fisheye_clip(int w, int h, double seconds) {
  synth::SynthOptions o;
  o.profile = "walking";
  o.seed = 5;
  o.width = w;
  o.height = h;
  o.duration_s = seconds;
  o.readout_ms = 25.0;
  o.lens = fixture_lens(w, h);
  o.scene_fov_scale = 1.3;
  o.sensor_margin_s = 0.5;
  return o;
}

TEST(SynthLens, EveryPixelIsTheSceneSeenThroughTheLensAtItsRowTime) {
  synth::SynthClip clip(fisheye_clip(160, 90, 0.5), scene());
  ASSERT_FALSE(clip.lens().is_pinhole());
  EXPECT_EQ(clip.intrinsics().fx, clip.lens().intrinsics().fx);
  const int k = 7;
  const auto& f = clip.log().frames[k];
  for (const auto& [x, y] : {std::pair{3.0, 4.0}, std::pair{80.0, 45.0}, std::pair{150.0, 88.0}}) {
    const core::TimeNs t =
        f.t_start_ns + static_cast<core::TimeNs>(static_cast<double>(f.readout_ns) * y / 90);
    const Eigen::Vector3d d = core::to_rotation_matrix(clip.real_orientation(t)).transpose() *
                              clip.lens().unproject({x, y}).ray;
    const cv::Matx33d& ks = clip.scene_camera();
    const double sx = (ks(0, 0) * d.x() + ks(0, 2) * d.z()) / d.z();
    const double sy = (ks(1, 1) * d.y() + ks(1, 2) * d.z()) / d.z();
    const synth::ScenePoint p = clip.trace(k, x, y);
    EXPECT_NEAR(p.texel.x, sx, 1e-6);
    EXPECT_NEAR(p.texel.y, sy, 1e-6);
  }
  cv::Mat frame;
  clip.render(k, frame);
  EXPECT_EQ(frame.size(), cv::Size(160, 90));
}

TEST(SynthLens, AccelerometerIsGravityInTheCameraFrameOfTheTruePath) {
  synth::SynthOptions o = fisheye_clip(64, 36, 2.0);
  o.gravity_roll_deg = 4.0;
  o.accel_noise_m_s2 = 0.0;
  synth::SynthClip clip(o, scene());
  ASSERT_EQ(clip.accel().size(), clip.log().gyro.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < clip.accel().size(); i += 17) {
    const core::TimeNs t = clip.log().gyro[i].t_ns;
    // Rotation only (walking has no translation by default): exactly g along up.
    const Eigen::Vector3d expected =
        core::to_rotation_matrix(clip.real_orientation(t)) * clip.up_world() * 9.80665;
    worst = std::max(worst, (clip.accel()[i] - expected).norm());
  }
  EXPECT_LT(worst, 1e-9);
  // The crooked hold shows: the intended camera's roll against up is the option's 4 degrees.
  const core::TimeNs mid = clip.log().frames[30].centre_ns();
  const Eigen::Vector3d up_cam =
      core::to_rotation_matrix(clip.intended_orientation(mid)) * clip.up_world();
  EXPECT_NEAR(std::atan2(up_cam.x(), -up_cam.y()) * 180 / M_PI, 4.0, 1.0);
}

// Residual of one stabilization of a fisheye clip: for output pixels on a grid, the angle
// between the scene direction the output shows and the one the same warp shows when the real
// camera sits at the virtual pose (its still look), in output pixels (angle x the output focal
// length). Both go through the dense map the renderer builds from the 12x12 mesh, so what the
// mesh's interpolation changes with the motion counts, and its static part (the same in every
// frame) does not. A perfect stabilizer has 0 whatever its look; assuming a pinhole leaves the
// lens's wobble.
struct Residual {
  double rms_px = 0.0;
  double max_px = 0.0;
};

Residual stabilize(synth::SynthClip& clip, const core::RollingShutterWarp& warp_template,
                   int k_begin, int k_end, cv::Mat* frame_out, int frame_k) {
  const core::Intrinsics& in = clip.intrinsics();
  const int w = in.width, h = in.height;
  core::RollingShutterWarp warp = warp_template;
  core::RollingShutterWarp still = warp_template;
  const auto& mp = warp.params();
  std::vector<core::RowPose> rows(static_cast<std::size_t>(mp.rows));
  std::vector<core::MeshPoint> mesh(warp.vertex_count());
  WarpGrid grid;
  grid.cols = mp.cols;
  grid.rows = mp.rows;
  grid.frame = cv::Size(w, h);
  grid.span = GridSpan::kFrameEdges;
  grid.x.resize(mesh.size());
  grid.y.resize(mesh.size());
  MeshRenderer renderer(grid.frame);
  MeshRenderer still_renderer(grid.frame);
  WarpGrid still_grid = grid;
  const double f_out = mp.zoom * in.fx;
  double sum2 = 0.0, worst = 0.0;
  long n = 0;
  for (int k = k_begin; k < k_end; ++k) {
    const auto& timing = clip.log().frames[static_cast<std::size_t>(k)];
    for (int s = 0; s < mp.rows; ++s) {
      const core::TimeNs t = timing.t_start_ns + timing.readout_ns * s / (mp.rows - 1);
      rows[static_cast<std::size_t>(s)] = {clip.real_orientation(t), 0.0, 0.0};
    }
    const core::Quat v = clip.intended_orientation(timing.centre_ns());
    warp.set_frame(rows, v);
    warp.inverse_mesh(mesh);
    for (std::size_t i = 0; i < mesh.size(); ++i) {
      grid.x[i] = static_cast<float>(mesh[i].x);
      grid.y[i] = static_cast<float>(mesh[i].y);
    }
    renderer.build_map(grid);
    still.set_frame(std::vector<core::RowPose>(1, core::RowPose{v, 0, 0}), v);
    still.inverse_mesh(mesh);
    for (std::size_t i = 0; i < mesh.size(); ++i) {
      still_grid.x[i] = static_cast<float>(mesh[i].x);
      still_grid.y[i] = static_cast<float>(mesh[i].y);
    }
    still_renderer.build_map(still_grid);
    const Eigen::Matrix3d rv_t = core::to_rotation_matrix(v).transpose();
    for (int y = h / 10; y < h - h / 10; y += 4) {
      for (int x = w / 10; x < w - w / 10; x += 4) {
        const cv::Vec2f p = renderer.dense_map().at<cv::Vec2f>(y, x);
        const core::TimeNs t =
            timing.t_start_ns +
            static_cast<core::TimeNs>(static_cast<double>(timing.readout_ns) * p[1] / h);
        const Eigen::Vector3d shown =
            core::to_rotation_matrix(clip.real_orientation(t)).transpose() *
            clip.lens().unproject({p[0], p[1]}).ray;
        const cv::Vec2f q = still_renderer.dense_map().at<cv::Vec2f>(y, x);
        const Eigen::Vector3d look = rv_t * clip.lens().unproject({q[0], q[1]}).ray;
        const double px =
            std::acos(std::clamp(shown.normalized().dot(look.normalized()), -1.0, 1.0)) * f_out;
        sum2 += px * px;
        worst = std::max(worst, px);
        ++n;
      }
    }
    if (frame_out && k == frame_k) {
      cv::Mat input;
      clip.render(k, input);
      renderer.remap(input, *frame_out);
    }
  }
  return {std::sqrt(sum2 / std::max(1L, n)), worst};
}

TEST(SynthLens, FisheyeClipStabilizedThroughItsLensBeatsThePinholeAssumption) {
  const char* figure_dir = std::getenv("DVS_LENS_FIGURE_DIR");
  const int w = figure_dir ? 640 : 256, h = figure_dir ? 360 : 144;
  synth::SynthClip clip(fisheye_clip(w, h, figure_dir ? 4.0 : 1.2), scene());
  core::WarpMeshParams mp;
  mp.zoom = 1.2;
  mp.rows = 12;
  mp.cols = 12;
  const core::RollingShutterWarp through_lens(clip.lens(), mp, core::LensOutput::kPinhole);
  const core::RollingShutterWarp same_look(clip.lens(), mp, core::LensOutput::kSameLens);
  const core::RollingShutterWarp pinhole(clip.intrinsics(), mp);
  const int n = clip.frame_count();
  const int shown = n / 2;
  cv::Mat a, b, c;
  const Residual lens_r = stabilize(clip, through_lens, 0, n, &a, shown);
  const Residual look_r = stabilize(clip, same_look, 0, n, &b, shown);
  const Residual pin_r = stabilize(clip, pinhole, 0, n, &c, shown);
  std::printf(
      "[lens residual] %dx%d %d frames: through the lens rms %.4f max %.4f px; same-lens "
      "output rms %.4f max %.4f px; pinhole assumed rms %.4f max %.4f px\n",
      w, h, n, lens_r.rms_px, lens_r.max_px, look_r.rms_px, look_r.max_px, pin_r.rms_px,
      pin_r.max_px);
  EXPECT_LT(lens_r.rms_px, 0.2 * pin_r.rms_px);
  EXPECT_LT(look_r.rms_px, 0.2 * pin_r.rms_px);
  EXPECT_LT(lens_r.max_px, 0.5 * pin_r.max_px);
  EXPECT_GT(pin_r.max_px, 0.5);
  if (figure_dir) {
    cv::Mat input;
    clip.render(shown, input);
    cv::Mat row1, row2, all;
    cv::hconcat(input, a, row1);
    cv::hconcat(b, c, row2);
    cv::vconcat(row1, row2, all);
    auto label = [&](const std::string& text, int x, int y) {
      cv::putText(all, text, {x + 8, y + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 3);
      cv::putText(all, text, {x + 8, y + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {255, 255, 255}, 1);
    };
    label("input (fisheye, rolling shutter)", 0, 0);
    label("through the lens, pinhole out", w, 0);
    label("through the lens, same look", 0, h);
    label("pinhole assumed", w, h);
    std::filesystem::create_directories(figure_dir);
    cv::imwrite(std::string(figure_dir) + "/fisheye_vs_pinhole_frame.png", all);
  }
}

// Horizon lock on a dvs_synth walking clip held 3 degrees crooked, with the camera's walking
// translation (the accelerometer sees its bob): the online stabilizer fed the clip's gyro and
// accelerometer keeps the output's roll against the clip's true gravity within 0.5 degrees
// (after the first 2 s, the filter's settling), with the EIS predictor and the crop limit on.
// (The roll is a property of the virtual pose, so no pixels are needed.)
TEST(SynthHorizon, WalkingClipOutputStaysLevelWithinHalfADegree) {
  synth::SynthOptions o;
  o.profile = "walking";
  o.seed = 9;
  o.width = 320;
  o.height = 180;
  o.duration_s = 10.0;
  o.gravity_roll_deg = 3.0;
  o.translation_scale = 1.0;  // walking's own camera translation: a ~1 m/s^2 bob
  synth::SynthClip clip(o, scene());
  core::online::OnlineOptions oo;
  oo.intrinsics = clip.intrinsics();
  oo.mesh.rows = 4;
  oo.mesh.cols = 4;
  oo.mesh.zoom = 1.35;
  for (bool lock : {false, true}) {
    oo.horizon.reset();
    if (lock) {
      oo.horizon = core::horizon::HorizonLockOptions{};
    }
    core::online::OnlineStabilizer stab(oo, std::make_unique<core::online::ExponentialPredictor>());
    const auto& log = clip.log();
    std::size_t next = 0;
    std::vector<core::online::FrameOutput> out;
    for (std::size_t i = 0; i < log.gyro.size(); ++i) {
      while (next < log.frames.size() &&
             log.frames[next].t_start_ns + log.frames[next].readout_ns <= log.gyro[i].t_ns) {
        stab.push_frame(log.frames[next++]);
      }
      stab.push_gyro(log.gyro[i]);
      stab.push_accel({log.gyro[i].t_ns, clip.accel()[i]});
      while (auto f = stab.pop())
        out.push_back(std::move(*f));
    }
    stab.finish();
    while (auto f = stab.pop())
      out.push_back(std::move(*f));
    ASSERT_EQ(out.size(), log.frames.size());
    double worst = 0.0;
    for (const auto& f : out) {
      if (f.timing.centre_ns() < log.frames.front().t_start_ns + 2'000'000'000)
        continue;
      worst =
          std::max(worst, std::abs(core::horizon::camera_roll(f.virtual_pose, clip.up_world())));
    }
    std::printf("[horizon] lock %s: max |roll| %.3f deg\n", lock ? "on" : "off",
                worst * 180 / M_PI);
    if (lock) {
      EXPECT_LT(worst * 180 / M_PI, 0.5);
    } else {
      EXPECT_GT(worst * 180 / M_PI, 2.0);
    }
  }
}

}  // namespace
}  // namespace dvs::video
