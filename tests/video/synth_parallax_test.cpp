// dvs_synth's parallax: camera translation and the near textured board.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "dvs/core/quaternion.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "test_util.hpp"

namespace dvs::video {
namespace {

using synth::SynthClip;
using synth::SynthOptions;

const cv::Mat& far_scene() {
  static const cv::Mat s = testing::textured_image({800, 600}, 11);
  return s;
}
const cv::Mat& near_texture() {
  static const cv::Mat s = testing::textured_image({400, 225}, 23);
  return s;
}

SynthOptions small(const std::string& profile) {
  SynthOptions o;
  o.profile = profile;
  o.seed = 5;
  o.width = 160;
  o.height = 90;
  o.fps = 15.0;
  o.duration_s = 1.0;
  o.sensor_margin_s = 0.2;
  return o;
}

double max_translation(const SynthClip& clip) {
  double m = 0.0;
  for (const auto& s : clip.translation_path()) {
    m = std::max(m, s.centre.norm());
  }
  return m;
}

// Pixel of world point x seen by the clip's camera in frame k, following the rolling shutter:
// the row is read at t0 + readout y / H, so iterate y until it sees itself. (Forward projection
// p ~ K(o) R (x - c), independent of the renderer's inverse board homography.)
Eigen::Vector2d project(const SynthClip& clip, int k, const Eigen::Vector3d& x) {
  const auto& f = clip.log().frames[static_cast<std::size_t>(k)];
  const auto& in = clip.intrinsics();
  Eigen::Vector2d p(0.0, 0.5 * in.height);
  for (int it = 0; it < 20; ++it) {
    const core::TimeNs t =
        f.t_start_ns +
        static_cast<core::TimeNs>(static_cast<double>(f.readout_ns) * p.y() / in.height);
    const Eigen::Vector3d c =
        core::to_rotation_matrix(clip.real_orientation(t)) * (x - clip.camera_centre(t));
    const Eigen::Vector2d o = clip.ois_offset(t);
    p = {in.fx * c.x() / c.z() + in.cx + o.x(), in.fy * c.y() / c.z() + in.cy + o.y()};
  }
  return p;
}

TEST(SynthParallax, ExistingProfilesStayPureRotations) {
  for (const char* profile : {"still", "walking", "running", "panning", "driving"}) {
    const SynthClip clip(small(profile), far_scene());
    EXPECT_EQ(clip.translation_scale(), 0.0) << profile;
    EXPECT_FALSE(clip.near_plane().has_value()) << profile;
    EXPECT_EQ(max_translation(clip), 0.0) << profile;
    EXPECT_EQ(clip.translation_path().size(), clip.camera_path().t_ns.size());
  }
}

TEST(SynthParallax, TranslationWithoutANearPlaneChangesNoPixelAndNoRotation) {
  SynthOptions moving = small("walking");
  moving.translation_scale = 1.0;
  SynthClip still_clip(small("walking"), far_scene());
  SynthClip moving_clip(moving, far_scene());
  EXPECT_GT(max_translation(moving_clip), 0.005);  // it does move (metres)
  ASSERT_EQ(still_clip.camera_path().q.size(), moving_clip.camera_path().q.size());
  for (std::size_t i = 0; i < still_clip.camera_path().q.size(); ++i) {
    EXPECT_EQ(still_clip.camera_path().q[i].w, moving_clip.camera_path().q[i].w);
    EXPECT_EQ(still_clip.camera_path().q[i].x, moving_clip.camera_path().q[i].x);
  }
  for (std::size_t i = 0; i < still_clip.log().gyro.size(); ++i) {
    EXPECT_EQ(still_clip.log().gyro[i].omega,
              moving_clip.log().gyro[i].omega);  // the gyro sees rotation
  }
  cv::Mat a, b;
  for (const int k : {0, 7, 14}) {
    still_clip.render(k, a);
    moving_clip.render(k, b);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "frame " << k;
  }
}

TEST(SynthParallax, ParallaxProfileHasABoardCoveringAboutHalfTheView) {
  SynthClip clip(small("parallax"), far_scene(), near_texture());
  EXPECT_EQ(clip.translation_scale(), 1.0);
  ASSERT_TRUE(clip.near_plane().has_value());
  EXPECT_DOUBLE_EQ(clip.near_plane()->depth_m, 2.5);
  EXPECT_GT(max_translation(clip), 0.005);
  int on_board = 0, total = 0;
  for (int y = 0; y < 90; y += 3) {
    for (int x = 0; x < 160; x += 3) {
      on_board += clip.trace(0, x, y).near ? 1 : 0;
      ++total;
    }
  }
  const double fraction = static_cast<double>(on_board) / total;
  EXPECT_GT(fraction, 0.4);
  EXPECT_LT(fraction, 0.75);
  // Rendered pixels on the board come from the near texture, the others from the scene.
  cv::Mat frame;
  clip.render(0, frame);
  const synth::ScenePoint centre = clip.trace(0, 80, 45);
  ASSERT_TRUE(centre.near);
  cv::Mat texel;
  cv::getRectSubPix(near_texture(), {1, 1}, cv::Point2f(centre.texel), texel);
  EXPECT_LT(cv::norm(frame.at<cv::Vec3b>(45, 80), texel.at<cv::Vec3b>(0, 0), cv::NORM_INF), 3.0);
  const synth::ScenePoint corner = clip.trace(0, 1, 1);
  ASSERT_FALSE(corner.near);
}

// A point of the board, projected forward with the true pose, is where the renderer's inverse
// finds that board point: with rolling shutter and OIS on, in every frame.
TEST(SynthParallax, TraceInvertsTheForwardProjectionOfTheBoard) {
  SynthOptions o = small("parallax");
  o.translation_scale = 5.0;
  o.ois = true;
  SynthClip clip(o, far_scene(), near_texture());
  const auto& np = *clip.near_plane();
  const Eigen::Vector3d x(0.3 * np.half_width_m, -0.2 * np.half_height_m, np.depth_m);
  const double ux = x.x() / np.depth_m, uy = x.y() / np.depth_m;
  const double hx = np.half_width_m / np.depth_m, hy = np.half_height_m / np.depth_m;
  const cv::Point2d expected((ux / (2 * hx) + 0.5) * np.texture_size.width - 0.5,
                             (uy / (2 * hy) + 0.5) * np.texture_size.height - 0.5);
  for (int k = 0; k < clip.frame_count(); k += 3) {
    const Eigen::Vector2d p = project(clip, k, x);
    const synth::ScenePoint s = clip.trace(k, p.x(), p.y());
    ASSERT_TRUE(s.near) << "frame " << k;
    EXPECT_NEAR(s.texel.x, expected.x, 1e-6) << "frame " << k;
    EXPECT_NEAR(s.texel.y, expected.y, 1e-6) << "frame " << k;
  }
}

// Sub-pixel position of `patch` (taken around `from` in frame a) in frame b near `guess`.
cv::Point2d track(const cv::Mat& a, const cv::Mat& b, cv::Point2d from, cv::Point2d guess) {
  constexpr int kHalf = 16, kSearch = 14;
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  const cv::Point pa(static_cast<int>(std::lround(from.x)), static_cast<int>(std::lround(from.y)));
  const cv::Point pg(static_cast<int>(std::lround(guess.x)),
                     static_cast<int>(std::lround(guess.y)));
  const cv::Mat patch = ga(cv::Rect(pa.x - kHalf, pa.y - kHalf, 2 * kHalf + 1, 2 * kHalf + 1));
  const cv::Rect area(pg.x - kHalf - kSearch, pg.y - kHalf - kSearch, 2 * (kHalf + kSearch) + 1,
                      2 * (kHalf + kSearch) + 1);
  cv::Mat score;
  cv::matchTemplate(gb(area), patch, score, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, nullptr, &best);
  auto peak = [](float l, float c, float r) {
    const float d = l - 2 * c + r;
    return d < 0 ? 0.5 * (l - r) / d : 0.0;
  };
  double dx = 0, dy = 0;
  if (best.x > 0 && best.x + 1 < score.cols)
    dx = peak(score.at<float>(best.y, best.x - 1), score.at<float>(best),
              score.at<float>(best.y, best.x + 1));
  if (best.y > 0 && best.y + 1 < score.rows)
    dy = peak(score.at<float>(best.y - 1, best.x), score.at<float>(best),
              score.at<float>(best.y + 1, best.x));
  // The patch centre sits kHalf into the match; the patch was cut at pa, not at `from`.
  return {area.x + best.x + dx + kHalf + (from.x - pa.x),
          area.y + best.y + dy + kHalf + (from.y - pa.y)};
}

// Rendered pixels: a textured point of the board moves between frames by the parallax the
// formula predicts, not by what the rotation alone would give.
TEST(SynthParallax, NearBoardMovesByThePredictedParallax) {
  SynthOptions o = small("parallax");
  o.width = 640;
  o.height = 360;
  o.readout_ms = 0.0;  // one pose per frame: the tracked patch is not sheared
  o.translation_scale = 3.0;
  SynthClip clip(o, far_scene(), near_texture());
  const auto& np = *clip.near_plane();
  const Eigen::Vector3d x(0.1 * np.half_width_m, 0.15 * np.half_height_m, np.depth_m);
  // The same direction at infinity: where the point would go if the camera only rotated.
  auto rotation_only = [&](int k) {
    const core::TimeNs t = clip.log().frames[static_cast<std::size_t>(k)].t_start_ns;
    const Eigen::Vector3d c = core::to_rotation_matrix(clip.real_orientation(t)) * x;
    const auto& in = clip.intrinsics();
    return Eigen::Vector2d(in.fx * c.x() / c.z() + in.cx, in.fy * c.y() / c.z() + in.cy);
  };
  const Eigen::Vector2d p0 = project(clip, 0, x);
  // The frame with the most parallax among those where the board is magnified by under 2% (a
  // patch tracker does not model scale).
  auto depth_at = [&](int j) {
    return np.depth_m -
           clip.camera_centre(clip.log().frames[static_cast<std::size_t>(j)].t_start_ns).z();
  };
  int k = 1;
  double best = 0.0;
  for (int j = 1; j < clip.frame_count(); ++j) {
    const Eigen::Vector2d pj = project(clip, j, x);
    const double parallax = ((pj - p0) - (rotation_only(j) - rotation_only(0))).norm();
    const double magnification = depth_at(0) / depth_at(j);
    if (parallax > best && (pj - p0).norm() < 12.0 && std::abs(magnification - 1.0) < 0.02) {
      best = parallax;
      k = j;
    }
  }
  ASSERT_GT(best, 2.0) << "the chosen motion must show parallax for the test to mean anything";
  cv::Mat f0, fk;
  clip.render(0, f0);
  clip.render(k, fk);
  const Eigen::Vector2d pk = project(clip, k, x);
  const cv::Point2d found = track(f0, fk, {p0.x(), p0.y()}, {pk.x(), pk.y()});
  const double error = std::hypot(found.x - pk.x(), found.y - pk.y());
  std::printf(
      "parallax: frame %d, board point moved %.3f px, of which %.3f px parallax; tracked "
      "position off the prediction by %.3f px\n",
      k, (pk - p0).norm(), best, error);
  // A patch tracker ignores the roll and magnification between the frames: ~0.1-0.4 px.
  EXPECT_LT(error, 0.5) << "frame " << k << " predicted (" << pk.x() << ", " << pk.y()
                        << ") found (" << found.x << ", " << found.y << ")";
  const Eigen::Vector2d rk = rotation_only(k) - rotation_only(0) + p0;
  EXPECT_GT(std::hypot(found.x - rk.x(), found.y - rk.y()), 1.5);
}

// Every rendered pixel shows the texel trace() names, on the board and off it, with the rolling
// shutter and OIS on (remap's bilinear weights are quantized to 1/32: a few grey levels).
TEST(SynthParallax, RenderedPixelsShowWhatTraceFinds) {
  SynthOptions o = small("parallax");
  o.translation_scale = 4.0;
  o.ois = true;
  SynthClip clip(o, far_scene(), near_texture());
  cv::Mat frame;
  for (const int k : {2, 11}) {
    clip.render(k, frame);
    int near = 0, far = 0;
    for (int y = 1; y < o.height - 1; y += 2) {
      for (int x = 1; x < o.width - 1; x += 2) {
        const synth::ScenePoint s = clip.trace(k, x, y);
        const cv::Mat& texture = s.near ? near_texture() : far_scene();
        if (s.texel.x < 1 || s.texel.y < 1 || s.texel.x > texture.cols - 2 ||
            s.texel.y > texture.rows - 2) {
          continue;  // the mirrored continuation or the board's replicated rim
        }
        cv::Mat texel;
        cv::getRectSubPix(texture, {1, 1}, cv::Point2f(s.texel), texel);
        ASSERT_LE(cv::norm(frame.at<cv::Vec3b>(y, x), texel.at<cv::Vec3b>(0, 0), cv::NORM_INF), 4.0)
            << "frame " << k << " pixel " << x << "," << y << (s.near ? " near" : " far");
        (s.near ? near : far) += 1;
      }
    }
    EXPECT_GT(near, 500);
    EXPECT_GT(far, 200);
  }
}

TEST(SynthParallax, DeterministicFromTheSeed) {
  SynthOptions o = small("parallax");
  SynthClip a(o, far_scene(), near_texture());
  SynthClip b(o, far_scene(), near_texture());
  o.seed = 6;
  SynthClip c(o, far_scene(), near_texture());
  ASSERT_EQ(a.translation_path().size(), b.translation_path().size());
  double diff_other = 0.0;
  for (std::size_t i = 0; i < a.translation_path().size(); ++i) {
    EXPECT_EQ(a.translation_path()[i].centre, b.translation_path()[i].centre);
    diff_other = std::max(diff_other,
                          (a.translation_path()[i].centre - c.translation_path()[i].centre).norm());
  }
  EXPECT_GT(diff_other, 1e-3);
  cv::Mat fa, fb, fc;
  a.render(9, fa);
  b.render(9, fb);
  c.render(9, fc);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa, fc, cv::NORM_INF), 10.0);
}

void expect_rejected(const SynthOptions& o, const std::string& words) {
  try {
    SynthClip clip(o, far_scene(), near_texture());
    ADD_FAILURE() << "accepted options that should fail with '" << words << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(SynthParallax, RejectsBadOptions) {
  SynthOptions o = small("parallax");
  o.near_depth_m = -1.0;
  expect_rejected(o, "near-plane depth");
  o = small("parallax");
  o.translation_scale = -0.5;
  expect_rejected(o, "translation scale");
  o = small("parallax");
  o.near_extent = 0.0;
  expect_rejected(o, "extent");
  o = small("parallax");
  o.near_depth_m = 0.05;  // the walk drifts further than that
  expect_rejected(o, "of the near plane");
  o = small("parallax");
  o.translation_scale = 1.0;
  std::vector<core::GyroSample> gyro;
  for (int i = 0; i < 2000; ++i) {
    gyro.push_back({static_cast<core::TimeNs>(i) * 2'500'000, Eigen::Vector3d::Zero()});
  }
  EXPECT_THROW(SynthClip(o, far_scene(), gyro), std::invalid_argument);
}

#ifdef DVS_SYNTH_EXE
// The tool reports bad values by name (exit 2, message on stderr).
TEST(SynthParallax, ToolRejectsBadParallaxOptions) {
  const auto dir = testing::scratch("synth_cli");
  for (const std::string bad :
       {"--near-depth-m -2", "--translation-scale -1", "--near-extent 0", "--near-depth-m abc"}) {
    const std::string log = (dir / "err.txt").string();
    const std::string cmd =
        std::string(DVS_SYNTH_EXE) + " --out " + dir.string() + " " + bad + " 2> " + log;
    const int rc = std::system(cmd.c_str());
    EXPECT_NE(rc, 0) << bad;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string option = bad.substr(0, bad.find(' '));
    EXPECT_NE(text.find(option), std::string::npos) << bad << ": " << text;
  }
}
#endif

}  // namespace
}  // namespace dvs::video
