// GoPro's embedded telemetry on three real camera files (tests/data/gopro-gpmf): the gpmd track
// demuxed and parsed, the sample rate fitted per file, the axis map per camera model, the
// in-camera stabilization verdict, and the one loader reading a GoPro MP4 with no sidecar.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/core/sensors/gpmf_log.hpp"
#include "dvs/video/gpmf_demux.hpp"
#include "dvs/video/recording_sync.hpp"
#include "dvs/video/video_recording.hpp"

namespace dvs::video {
namespace {

std::string sample(const std::string& name) {
  return std::string(DVS_SOURCE_DIR) + "/tests/data/gopro-gpmf/" + name;
}

core::GpmfTelemetry telemetry(const std::string& name) {
  std::optional<core::GpmfTelemetry> t = read_gpmf_file(sample(name));
  if (!t) {
    ADD_FAILURE() << name << ": no gpmd track found";
    return {};
  }
  return *t;
}

TEST(GoProGpmf, KarmaHero5ReadWithItsFittedRateAndModelTable) {
  const core::GpmfTelemetry t = telemetry("karma.mp4");
  ASSERT_EQ(t.payload_start_ns.size(), 13u);
  const core::GpmfSeries& g = *t.find("GYRO");
  EXPECT_EQ(g.name, "Gyroscope (z,x,y)");
  EXPECT_EQ(g.count(), 4795u);
  const core::GpmfClock c = core::fit_gpmf_clock(t, g);
  EXPECT_NEAR(c.rate_hz(), 397.2, 0.1);  // measured 397.20 Hz (README: ~397 Hz)
  EXPECT_LT(c.max_residual_ns, 10e6);
  EXPECT_NEAR(core::fit_gpmf_clock(t, *t.find("ACCL")).rate_hz(), 198.6, 0.1);
  const core::GpmfAxisMap m = core::gpmf_axis_map(t);
  EXPECT_NE(m.source.find("HERO5"), std::string::npos);
  // HERO5 stores GoPro's ORIO order Z,X,Y already: Gyroflow's XYZ.
  EXPECT_EQ(core::orientation_from_camera_map(m.camera_from_file), "XYZ");
  EXPECT_FALSE(core::gpmf_stabilization(t).in_camera);
}

// The axis map against the picture, not against our writer: karma.mp4's one clear motion is a
// slow gimbal pan (~13 deg in 12 s). Per pair of frames, the image's horizontal shift (a
// translation + roll fitted to KLT tracks) must follow -f x the yaw the mapped gyro turned
// through (+omega_y pans right, the scene moves left), and not the pitch or roll rates.
// dvs_sync cannot check this file (its pitch and roll columns carry a ~0.8 deg/s bias that the
// gimbal-steadied picture does not show, and the vibration is not in the picture either).
TEST(GoProGpmf, Hero5AxisTableFollowsThePictureOfThePan) {
  const VideoRecording vr = open_video_recording(sample("karma.mp4"));
  const core::Recording& r = vr.recording;
  const std::vector<core::MatchRow> rows = track_features(vr.source, 2, 360, {});
  const double cx = vr.info.width / 2.0;
  const double cy = vr.info.height / 2.0;
  // Integrated camera-frame rotation (rad) per axis between two times, from the gyro.
  auto turned = [&](core::TimeNs t0, core::TimeNs t1) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (std::size_t i = 1; i < r.log.gyro.size(); ++i) {
      const core::TimeNs lo = std::max(t0, r.log.gyro[i - 1].t_ns);
      const core::TimeNs hi = std::min(t1, r.log.gyro[i].t_ns);
      if (hi > lo) {
        a += r.log.gyro[i].omega * (static_cast<double>(hi - lo) * 1e-9);
      }
    }
    return a;
  };
  std::vector<double> tx;
  std::vector<Eigen::Vector3d> rot;
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (; j < rows.size() && rows[j].frame_a == rows[i].frame_a; ++j) {
      const double x = rows[j].xa - cx, y = rows[j].ya - cy;
      const double dx = rows[j].xb - rows[j].xa, dy = rows[j].yb - rows[j].ya;
      if (std::abs(dx) > 5 || std::abs(dy) > 5) {
        continue;
      }
      // dx = tx - th y, dy = ty + th x
      const Eigen::Vector3d gx(1, 0, -y), gy(0, 1, x);
      a += gx * gx.transpose() + gy * gy.transpose();
      b += gx * dx + gy * dy;
    }
    const auto f = static_cast<std::size_t>(rows[i].frame_a);
    tx.push_back(a.ldlt().solve(b)[0]);
    rot.push_back(turned(r.log.frames[f].t_start_ns, r.log.frames[f + 1].t_start_ns));
    i = j;
  }
  ASSERT_GT(tx.size(), 200u);
  auto corr = [&](int axis) {
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < tx.size(); ++k) {
      mx += tx[k];
      my += -rot[k][axis];
    }
    mx /= tx.size();
    my /= tx.size();
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t k = 0; k < tx.size(); ++k) {
      sxy += (tx[k] - mx) * (-rot[k][axis] - my);
      sxx += (tx[k] - mx) * (tx[k] - mx);
      syy += (-rot[k][axis] - my) * (-rot[k][axis] - my);
    }
    return sxy / std::sqrt(sxx * syy);
  };
  std::printf("corr pitch %.3f yaw %.3f roll %.3f over %zu pairs\n", corr(0), corr(1), corr(2),
              tx.size());
  // Measured: yaw 0.814, pitch 0.442, roll 0.042 over 358 pairs (the pan is in the second half).
  EXPECT_GT(corr(1), 0.75);
  EXPECT_LT(std::abs(corr(0)), corr(1) - 0.3);
  EXPECT_LT(std::abs(corr(2)), corr(1) - 0.3);
}

TEST(GoProGpmf, MaxHasStmpOrinAndItsImageOrientationCorrection) {
  const core::GpmfTelemetry t = telemetry("max-heromode.mp4");
  const core::GpmfSeries& g = *t.find("GYRO");
  EXPECT_EQ(g.orin, "XzY");
  const core::GpmfClock c = core::fit_gpmf_clock(t, g);
  EXPECT_TRUE(c.from_stmp);
  EXPECT_NEAR(c.rate_hz(), 197.45, 0.05);  // measured 197.455 Hz
  EXPECT_LT(c.max_residual_ns, 0.1e6);     // STMP: 0.021 ms
  EXPECT_EQ(core::orientation_from_camera_map(core::gpmf_axis_map(t).camera_from_file), "yXZ");
  const core::GpmfStabilization s = core::gpmf_stabilization(t);
  EXPECT_TRUE(s.in_camera);
  EXPECT_TRUE(s.undoable);
  EXPECT_NEAR(s.max_iori_deg, 19.4, 0.2);
  EXPECT_NEAR(std::stod(t.settings.at("SROT")), 20.6, 0.01);  // udta SROT, ms
  const core::EmbeddedLog e = core::gpmf_embedded_log(t);
  ASSERT_TRUE(e.readout_ns);
  EXPECT_EQ(*e.readout_ns, 0);  // undone: the camera's warp corrected the shutter
}

TEST(GoProGpmf, Hero7HyperSmoothIsDetectedFromItsSettings) {
  const core::GpmfTelemetry t = telemetry("hero7.mp4");
  EXPECT_EQ(t.settings.at("MINF"), "HERO7 Black");
  const core::GpmfStabilization s = core::gpmf_stabilization(t);
  EXPECT_TRUE(s.in_camera);
  EXPECT_FALSE(s.undoable);  // no IORI: the correction is not in the file
  EXPECT_NE(s.evidence.find("EISE=Y"), std::string::npos) << s.evidence;
  const core::GpmfClock c = core::fit_gpmf_clock(t, *t.find("GYRO"));
  EXPECT_NEAR(c.rate_hz(), 198.3, 0.2);  // first and last payloads dropped as outliers
  EXPECT_LT(c.max_residual_ns, 10e6);
  const core::EmbeddedLog e = core::gpmf_embedded_log(t);
  ASSERT_TRUE(e.readout_ns);
  EXPECT_NEAR(*e.readout_ns / 1e6, 8.015, 0.01);  // SROT stream
}

TEST(GoProGpmf, LoaderReadsKarmaWithNoSidecarAndKeepsEveryFrame) {
  const VideoRecording vr = open_video_recording(sample("karma.mp4"));
  const core::Recording& r = vr.recording;
  EXPECT_EQ(r.format, core::RecordingFormat::kEmbedded);
  EXPECT_EQ(r.metadata.at("format"), "GoPro GPMF");
  EXPECT_EQ(r.log.frames.size(), 362u);
  EXPECT_EQ(r.log.gyro.size(), 4795u);
  EXPECT_FALSE(r.lens_hint.empty());
  // The last frame lies inside the gyro log.
  EXPECT_GT(r.log.gyro.back().t_ns, r.log.frames.back().t_start_ns + 33'000'000);
}

TEST(GoProGpmf, MaxInCameraStabilizationIsUndoneFromCoriAndIori) {
  const VideoRecording vr = open_video_recording(sample("max-heromode.mp4"));
  const core::Recording& r = vr.recording;
  EXPECT_FALSE(r.in_camera_stabilized);
  EXPECT_NE(r.metadata.at("in_camera_stabilization").find("undone"), std::string::npos);
  EXPECT_EQ(r.log.frames.size(), 315u);
  EXPECT_EQ(r.log.frames.front().readout_ns, 0);  // the camera corrected the shutter
  // One rate per frame, from frame 0 on: the log covers every frame.
  EXPECT_LE(r.log.gyro.front().t_ns, r.log.frames.front().t_start_ns);
  EXPECT_GE(r.log.gyro.back().t_ns, r.log.frames.back().t_start_ns);
  // What the camera removed is the shake: frame to frame, the picture's rate must change far
  // less than the body's (measured rms of successive differences: picture 0.021 rad/s, body
  // 0.17 rad/s from the gyro averaged per frame).
  const core::GpmfTelemetry t = telemetry("max-heromode.mp4");
  const core::EmbeddedLog raw = core::gpmf_embedded_log(t);
  double picture = 0.0;
  for (std::size_t i = 2; i < r.log.gyro.size(); ++i) {
    picture += (r.log.gyro[i].omega - r.log.gyro[i - 1].omega).squaredNorm();
  }
  picture = std::sqrt(picture / static_cast<double>(r.log.gyro.size() - 2));
  const core::GpmfSeries& gy = *t.find("GYRO");
  const core::GpmfClock c = core::fit_gpmf_clock(t, gy);
  std::vector<Eigen::Vector3d> per_frame;
  for (std::size_t f = 0; f + 1 < r.log.frames.size(); ++f) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int k = 0;
    for (std::size_t i = 0; i < gy.count(); ++i) {
      const core::TimeNs ti = c.sample_time_ns(i);
      if (ti > r.log.frames[f].t_start_ns && ti <= r.log.frames[f + 1].t_start_ns) {
        sum += Eigen::Vector3d(gy.values[3 * i], gy.values[3 * i + 1], gy.values[3 * i + 2]);
        ++k;
      }
    }
    per_frame.push_back(sum / std::max(k, 1));
  }
  double body = 0.0;
  for (std::size_t i = 1; i < per_frame.size(); ++i) {
    body += (per_frame[i] - per_frame[i - 1]).squaredNorm();
  }
  body = std::sqrt(body / static_cast<double>(per_frame.size() - 1));
  std::printf("frame-to-frame rate change: picture %.4f rad/s, body %.4f rad/s\n", picture, body);
  EXPECT_LT(picture, 0.25 * body);
  EXPECT_FALSE(raw.in_camera_stabilized);
}

TEST(GoProGpmf, InCameraStabilizedFilesAreRefusedUnlessAccepted) {
  for (const char* name : {"hero7.mp4"}) {
    try {
      open_video_recording(sample(name));
      ADD_FAILURE() << name << ": accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("stabilized this video itself"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("HyperSmooth off"), std::string::npos) << e.what();
    }
    core::RecordingHints h;
    h.in_camera_stabilization = core::InCameraStabilization::kAccept;
    const VideoRecording vr = open_video_recording(sample(name), h);
    EXPECT_TRUE(vr.recording.in_camera_stabilized);
    EXPECT_EQ(static_cast<long>(vr.recording.log.frames.size()), vr.info.frame_count);
  }
}

}  // namespace
}  // namespace dvs::video
