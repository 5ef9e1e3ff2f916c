#include "options.hpp"

#include <algorithm>
#include <sstream>

#include "dvs/tools/cli.hpp"
#include "dvs/video/synth/motion_profile.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::synth_tool {
namespace {

using tools::UsageError;

constexpr const char* kHelp = R"(usage: dvs_synth --out DIR [options]

Renders a shaky clip of a photograph (a plane at infinity, and with --near-depth-m or the
parallax profile a nearer textured board) with exact ground truth and writes, into DIR/NAME/:
  NAME.mp4                  the video
  NAME.gcsv                 gyro log, Gyroflow .gcsv v1.3 (time 0 = first frame)
  NAME_frame.txt, NAME_gyro.txt, NAME_ois.txt   the paper's dataset layout (ois only with --ois)
  intended.csv              true intended path, t_ns,qx,qy,qz,qw at every gyro sample time
  intended_per_frame.csv    the same at each frame's centre time (a perfect stabilizer's output)
  camera.csv                true real camera orientation at every gyro sample time
  translation.csv           true camera centre, t_ns,x_m,y_m,z_m in the world frame of
                            intended.csv (origin: the centre at the first gyro sample)
  NAME.lens.json            with --lens: the lens profile the clip was rendered through
  synth.json                every parameter, the intrinsics and the frame count
A rerun into the same DIR/NAME replaces these files only with -y (-n: never; default: refused
with exit status 2 before any work); each is written under a temporary name and renamed when
complete, and then those of the earlier run that this one does not write are removed (only
these), so none is left over from an earlier run with other options. No input (--scene, --lens,
--gyro-log and the files it is read from, --config) may be one of them.
  -y, --overwrite           replace the files of an earlier run in DIR/NAME
  -n                        never replace one

options:
  --profile NAME        still | walking | running | panning | driving | parallax   (walking)
  --gyro-log PATH       take the motion from a real recording instead: anything dvs_run reads
                        (a .gcsv, a dvs-sensors CSV, a paper-layout or phone-capture folder); its
                        integrated physical gyro is the real camera and its offline Gaussian
                        smoothing (sigma --intended-sigma s, 0.5) the truth
  --gyro-calibration FILE  the recording's calibration (axes, clock), when not beside it
  --intended-sigma S    see --gyro-log, 0.01..100 (0.5)
  --name NAME           clip name (the profile name)
  --seed N              random seed: every random choice derives from it (1)
  --width W --height H  frame size, even numbers, 16..7680 x 16..4320 (1920x1080): the encoders
                        keep even sizes only, so an odd one is refused
  --fps F               frame rate, 1..1000 (30)
  --duration S          seconds, 0.1..3600 (10)
  --width-over-focal R  W / f, 0.05..20 (1.27)
  --readout-ms MS       rolling-shutter readout, top to bottom, 0 .. one frame period; 0 = global
                        (25)
  --exposure-ms MS      logged exposure, 0 .. one frame period (10)
  --gyro-hz HZ          gyro rate, 10..10000 (400)
  --gyro-noise R        gyro white noise, rad/s standard deviation per sample, 0..1 (0.003)
  --gyro-bias X,Y,Z     gyro bias, rad/s, each within +-10 (0,0,0)
  --ois                 simulate OIS (lens shift cancelling part of the shake) and log it
  --ois-gain G          fraction of the shake's image motion cancelled, 0..1 (0.7)
  --ois-max-px P        lens travel limit in pixels, 0..10000 (0: 2% of the width)
  --ois-hz HZ           OIS log rate, 1..10000 (200)
  --scene PATH          photograph to use (the project's fixture)
  --scene-fov-scale S   the photo spans S times the output's horizontal FOV, 0.1..10 (1.0)
  --translation-scale S multiplies the profile's camera translation, 0..100 (1 for parallax, 0
                        for the other profiles; must be 0 with --gyro-log)
  --near-depth-m D      depth in metres of a near textured board, 0..10000, 0 = none (2.5 for
                        parallax, 0 for the other profiles)
  --near-extent E       the board covers E of the first view's width and height, 0.01..3 (0.75)
  --near-scene PATH     the board's texture (the --scene photo mirrored and cropped)
  --lens FILE           render through this camera lens: a Gyroflow lens profile (.json),
                        scaled to the frame size (same aspect ratio); the log's intrinsics are
                        the lens's and --width-over-focal is not used (default: a pinhole)
  --gravity-roll-deg D  hold the intended path rolled by D degrees against gravity, -45..45
                        (0: level); the accelerometer (in the .gcsv, ax,ay,az in g) always
                        follows the truth
  --accel-noise A       accelerometer white noise, m/s^2 per sample and axis, 0..100 (0.05)
  --codec C             mp4v | h264 (mp4v)
)";

Eigen::Vector3d to_vec3(const std::string& key, const std::string& v) {
  std::stringstream ss(v);
  std::string part[3];
  const CLI::Validator in_range = tools::number_in(-10, 10);
  if (!std::getline(ss, part[0], ',') || !std::getline(ss, part[1], ',') ||
      !std::getline(ss, part[2]) || !in_range(part[0]).empty() || !in_range(part[1]).empty() ||
      !in_range(part[2]).empty()) {
    throw UsageError(key + ": expected X,Y,Z, numbers within +-10, got '" + v + "'");
  }
  return {std::stod(part[0]), std::stod(part[1]), std::stod(part[2])};
}

}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  using tools::add_number;
  auto& o = a.synth;
  a.scene_path = DVS_DEFAULT_SCENE;
  CLI::App app;
  tools::configure(app, "dvs_synth", kHelp);
  app.add_option("--out", a.out_dir);
  app.add_option("--profile", o.profile);
  app.add_option("--gyro-log", a.gyro_log);
  app.add_option("--gyro-calibration", a.gyro_calibration);
  add_number(app, "--intended-sigma", a.intended_sigma, 0.01, 100);
  app.add_option("--name", a.name);
  add_number(app, "--seed", o.seed, 0, 1e18);
  add_number(app, "--width", o.width, 16, 7680);
  add_number(app, "--height", o.height, 16, 4320);
  add_number(app, "--fps", o.fps, 1, 1000);
  add_number(app, "--duration", o.duration_s, 0.1, 3600);
  add_number(app, "--width-over-focal", o.width_over_focal, 0.05, 20);
  add_number(app, "--readout-ms", o.readout_ms, 0, 1000);
  add_number(app, "--exposure-ms", o.exposure_ms, 0, 1000);
  add_number(app, "--gyro-hz", o.gyro_hz, 10, 10000);
  add_number(app, "--gyro-noise", o.gyro_noise_rad_s, 0, 1);
  std::string bias;
  app.add_option("--gyro-bias", bias);
  app.add_flag("--ois", o.ois);
  add_number(app, "--ois-gain", o.ois_gain, 0, 1);
  add_number(app, "--ois-max-px", o.ois_max_px, 0, 10000);
  add_number(app, "--ois-hz", o.ois_hz, 1, 10000);
  app.add_option("--scene", a.scene_path);
  add_number(app, "--scene-fov-scale", o.scene_fov_scale, 0.1, 10);
  add_number(app, "--translation-scale", o.translation_scale, 0, 100);
  add_number(app, "--near-depth-m", o.near_depth_m, 0, 10000);
  add_number(app, "--near-extent", o.near_extent, 0.01, 3);
  app.add_option("--near-scene", a.near_scene_path);
  app.add_option("--lens", a.lens_path);
  add_number(app, "--gravity-roll-deg", o.gravity_roll_deg, -45, 45);
  add_number(app, "--accel-noise", o.accel_noise_m_s2, 0, 100);
  app.add_option("--codec", a.codec);
  tools::OverwriteFlags overwrite;
  tools::add_overwrite_flags(app, overwrite);
  return tools::parse(app, argc, argv, [&] {
    a.overwrite = overwrite.policy();
    a.config_files = tools::config_files(app);
    if (a.out_dir.empty()) {
      throw UsageError("--out DIR is required");
    }
    if (o.width % 2 != 0 || o.height % 2 != 0) {
      throw UsageError(
          "--width and --height must be even (the encoders keep even frame sizes "
          "only), got " +
          std::to_string(o.width) + "x" + std::to_string(o.height));
    }
    const double period_ms = 1000.0 / o.fps;
    if (o.readout_ms > period_ms || o.exposure_ms > period_ms) {
      throw UsageError(
          "--readout-ms and --exposure-ms (25 and 10 when not given) must not "
          "exceed one frame period, " +
          std::to_string(period_ms) + " ms at --fps " + std::to_string(o.fps) + "; got " +
          std::to_string(o.readout_ms) + " and " + std::to_string(o.exposure_ms));
    }
    if (!bias.empty()) {
      o.gyro_bias_rad_s = to_vec3("--gyro-bias", bias);
    }
    const auto names = video::synth::motion_profile_names();
    if (a.gyro_log.empty() && std::find(names.begin(), names.end(), o.profile) == names.end()) {
      std::string list;
      for (const auto& n : names) {
        list += (list.empty() ? "" : ", ") + n;
      }
      throw UsageError("--profile: expected one of " + list + ", got '" + o.profile + "'");
    }
    try {
      video::parse_codec(a.codec);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--codec: ") + e.what());
    }
    if (!a.gyro_log.empty() && o.translation_scale.value_or(0.0) != 0.0) {
      throw UsageError(
          "--translation-scale must be 0 with --gyro-log (a gyro log holds no translation)");
    }
    if (a.name.empty()) {
      a.name = a.gyro_log.empty() ? o.profile : "recorded";
    }
    if (a.name.find('/') != std::string::npos || a.name == "." || a.name == "..") {
      throw UsageError("--name must be a plain name (it names a folder in --out), got '" + a.name +
                       "'");
    }
    for (const char* word : {"frame", "gyro", "ois"}) {
      // The paper layout's reader finds its files by these words.
      if (a.name.find(word) != std::string::npos) {
        throw UsageError("--name must not contain '" + std::string(word) +
                         "': the dataset reader finds its files by that word");
      }
    }
  });
}

}  // namespace dvs::synth_tool
