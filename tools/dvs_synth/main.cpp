// dvs_synth: renders a shaky clip with exact ground truth (see PROFILES.md beside this file).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "dvs/core/lens/lens_profile.hpp"
#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "dvs/video/video_io.hpp"

namespace {

const char* kUsage = R"(usage: dvs_synth --out DIR [options]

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

options:
  --profile NAME        still | walking | running | panning | driving | parallax   (walking)
  --gyro-log PATH       take the motion from a real recording instead: anything dvs_run reads
                        (a .gcsv, a dvs-sensors CSV, a paper-layout or phone-capture folder); its
                        integrated physical gyro is the real camera and its offline Gaussian
                        smoothing (sigma --intended-sigma s, 0.5) the truth
  --gyro-calibration FILE  the recording's calibration (axes, clock), when not beside it
  --intended-sigma S    see --gyro-log (0.5)
  --name NAME           clip name (the profile name)
  --seed N              random seed: every random choice derives from it (1)
  --width W --height H  frame size (1920x1080)
  --fps F               frame rate (30)
  --duration S          seconds (10)
  --width-over-focal R  W / f (1.27)
  --readout-ms MS       rolling-shutter readout, top to bottom; 0 = global (25)
  --exposure-ms MS      logged exposure (10)
  --gyro-hz HZ          gyro rate (400)
  --gyro-noise R        gyro white noise, rad/s standard deviation per sample (0.003)
  --gyro-bias X,Y,Z     gyro bias, rad/s (0,0,0)
  --ois                 simulate OIS (lens shift cancelling part of the shake) and log it
  --ois-gain G          fraction of the shake's image motion cancelled (0.7)
  --ois-max-px P        lens travel limit in pixels (2% of the width)
  --ois-hz HZ           OIS log rate (200)
  --scene PATH          photograph to use (the project's fixture)
  --scene-fov-scale S   the photo spans S times the output's horizontal FOV (1.0)
  --translation-scale S multiplies the profile's camera translation (1 for parallax, 0 for the
                        other profiles; must be 0 with --gyro-log)
  --near-depth-m D      depth in metres of a near textured board, 0 = none (2.5 for parallax,
                        0 for the other profiles)
  --near-extent E       the board covers E of the first view's width and height (0.75)
  --near-scene PATH     the board's texture (the --scene photo mirrored and cropped)
  --lens FILE           render through this camera lens: a Gyroflow lens profile (.json),
                        scaled to the frame size (same aspect ratio); the log's intrinsics are
                        the lens's and --width-over-focal is not used (default: a pinhole)
  --gravity-roll-deg D  hold the intended path rolled by D degrees against gravity (0: level);
                        the accelerometer (in the .gcsv, ax,ay,az in g) always follows the truth
  --accel-noise A       accelerometer white noise, m/s^2 per sample and axis (0.05)
  --codec C             mp4v | h264 (mp4v)
  --help
)";

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "dvs_synth: " << msg << "\n(run dvs_synth --help for the options)\n";
  std::exit(2);
}

double to_double(const std::string& key, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0')
    usage_error(key + " expects a number, got '" + v + "'");
  return d;
}

Eigen::Vector3d to_vec3(const std::string& key, const std::string& v) {
  std::stringstream ss(v);
  std::string a, b, c;
  if (!std::getline(ss, a, ',') || !std::getline(ss, b, ',') || !std::getline(ss, c)) {
    usage_error(key + " expects X,Y,Z, got '" + v + "'");
  }
  return {to_double(key, a), to_double(key, b), to_double(key, c)};
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\')
      o += '\\';
    o += c;
  }
  return o;
}

}  // namespace

namespace {

// The same samples on a clock `t0` earlier.
dvs::core::SensorLog shifted(dvs::core::SensorLog log, dvs::core::TimeNs t0) {
  for (auto& g : log.gyro) {
    g.t_ns -= t0;
  }
  for (auto& s : log.ois) {
    s.t_ns -= t0;
  }
  for (auto& f : log.frames) {
    f.t_start_ns -= t0;
  }
  return log;
}

dvs::core::smoothing::PosePath shifted(const dvs::core::smoothing::PosePath& p,
                                       dvs::core::TimeNs t0) {
  dvs::core::smoothing::PosePath out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    out.push_back(p.t_ns[k] - t0, p.q[k]);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using dvs::video::synth::SynthOptions;
  SynthOptions o;
  std::string out_dir, name, scene_path = DVS_DEFAULT_SCENE, codec = "mp4v", gyro_log,
                             gyro_calibration, near_scene_path, lens_path;
  double intended_sigma = 0.5;
  const std::map<std::string, int> takes_value = {{"--profile", 1},
                                                  {"--name", 1},
                                                  {"--seed", 1},
                                                  {"--width", 1},
                                                  {"--height", 1},
                                                  {"--fps", 1},
                                                  {"--duration", 1},
                                                  {"--width-over-focal", 1},
                                                  {"--readout-ms", 1},
                                                  {"--exposure-ms", 1},
                                                  {"--gyro-hz", 1},
                                                  {"--gyro-noise", 1},
                                                  {"--gyro-bias", 1},
                                                  {"--ois", 0},
                                                  {"--ois-gain", 1},
                                                  {"--ois-max-px", 1},
                                                  {"--ois-hz", 1},
                                                  {"--scene", 1},
                                                  {"--scene-fov-scale", 1},
                                                  {"--codec", 1},
                                                  {"--out", 1},
                                                  {"--help", 0},
                                                  {"--gyro-log", 1},
                                                  {"--gyro-calibration", 1},
                                                  {"--intended-sigma", 1},
                                                  {"--translation-scale", 1},
                                                  {"--near-depth-m", 1},
                                                  {"--near-extent", 1},
                                                  {"--near-scene", 1},
                                                  {"--lens", 1},
                                                  {"--gravity-roll-deg", 1},
                                                  {"--accel-noise", 1}};
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    const auto it = takes_value.find(key);
    if (it == takes_value.end())
      usage_error("unknown option '" + key + "'");
    std::string v;
    if (it->second) {
      if (i + 1 >= argc)
        usage_error(key + " needs a value");
      v = argv[++i];
    }
    if (key == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (key == "--profile") {
      o.profile = v;
    } else if (key == "--name") {
      name = v;
    } else if (key == "--seed") {
      o.seed = static_cast<std::uint64_t>(to_double(key, v));
    } else if (key == "--width") {
      o.width = static_cast<int>(to_double(key, v));
    } else if (key == "--height") {
      o.height = static_cast<int>(to_double(key, v));
    } else if (key == "--fps") {
      o.fps = to_double(key, v);
    } else if (key == "--duration") {
      o.duration_s = to_double(key, v);
    } else if (key == "--width-over-focal") {
      o.width_over_focal = to_double(key, v);
    } else if (key == "--readout-ms") {
      o.readout_ms = to_double(key, v);
    } else if (key == "--exposure-ms") {
      o.exposure_ms = to_double(key, v);
    } else if (key == "--gyro-hz") {
      o.gyro_hz = to_double(key, v);
    } else if (key == "--gyro-noise") {
      o.gyro_noise_rad_s = to_double(key, v);
    } else if (key == "--gyro-bias") {
      o.gyro_bias_rad_s = to_vec3(key, v);
    } else if (key == "--ois") {
      o.ois = true;
    } else if (key == "--ois-gain") {
      o.ois_gain = to_double(key, v);
    } else if (key == "--ois-max-px") {
      o.ois_max_px = to_double(key, v);
    } else if (key == "--ois-hz") {
      o.ois_hz = to_double(key, v);
    } else if (key == "--scene") {
      scene_path = v;
    } else if (key == "--scene-fov-scale") {
      o.scene_fov_scale = to_double(key, v);
    } else if (key == "--codec") {
      codec = v;
    } else if (key == "--gyro-log") {
      gyro_log = v;
    } else if (key == "--gyro-calibration") {
      gyro_calibration = v;
    } else if (key == "--intended-sigma") {
      intended_sigma = to_double(key, v);
    } else if (key == "--translation-scale") {
      o.translation_scale = to_double(key, v);
      if (!(*o.translation_scale >= 0.0))
        usage_error("--translation-scale must be >= 0, got '" + v + "'");
    } else if (key == "--near-depth-m") {
      o.near_depth_m = to_double(key, v);
      if (!(*o.near_depth_m >= 0.0))
        usage_error("--near-depth-m must be >= 0 metres (0 = no near plane), got '" + v + "'");
    } else if (key == "--near-extent") {
      o.near_extent = to_double(key, v);
      if (!(o.near_extent > 0.0 && o.near_extent <= 3.0))
        usage_error("--near-extent must be in (0, 3], got '" + v + "'");
    } else if (key == "--near-scene") {
      near_scene_path = v;
    } else if (key == "--lens") {
      lens_path = v;
    } else if (key == "--gravity-roll-deg") {
      o.gravity_roll_deg = to_double(key, v);
      if (!(std::abs(o.gravity_roll_deg) <= 45.0))
        usage_error("--gravity-roll-deg must be within +-45, got '" + v + "'");
    } else if (key == "--accel-noise") {
      o.accel_noise_m_s2 = to_double(key, v);
      if (!(o.accel_noise_m_s2 >= 0.0))
        usage_error("--accel-noise must be >= 0, got '" + v + "'");
    } else if (key == "--out") {
      out_dir = v;
    }
  }
  if (out_dir.empty())
    usage_error("--out DIR is required");
  if (!gyro_log.empty() && o.translation_scale.value_or(0.0) != 0.0)
    usage_error("--translation-scale must be 0 with --gyro-log (a gyro log holds no translation)");
  if (name.empty()) {
    name = gyro_log.empty() ? o.profile : "recorded";
  }
  for (const char* word : {"frame", "gyro", "ois"}) {
    // The paper layout's reader finds its files by these words.
    if (name.find(word) != std::string::npos) {
      usage_error("--name must not contain '" + std::string(word) +
                  "': the dataset reader finds its files by that word");
    }
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat scene = cv::imread(scene_path, cv::IMREAD_COLOR);
    if (scene.empty()) {
      throw std::runtime_error(scene_path + ": cannot be read as an image");
    }
    cv::Mat near_scene;
    if (!near_scene_path.empty()) {
      near_scene = cv::imread(near_scene_path, cv::IMREAD_COLOR);
      if (near_scene.empty()) {
        throw std::runtime_error(near_scene_path + ": cannot be read as an image");
      }
    }
    if (!lens_path.empty()) {
      o.lens = dvs::video::lens_option(lens_path, o.width, o.height);
    }
    std::optional<dvs::video::synth::SynthClip> made;
    if (gyro_log.empty()) {
      made.emplace(o, scene, near_scene);
    } else {
      // Any recording dvs reads, through the one loader (a calibration beside it, or named,
      // gives its axes and clock); only its physical gyro rates are used.
      dvs::core::RecordingHints hints;
      hints.calibration = gyro_calibration;
      if (dvs::core::detect_format(gyro_log) == dvs::core::RecordingFormat::kGcsv) {
        hints.video_frame_times_ns = {0};  // a .gcsv needs frame times; none are used here
      }
      hints.video_width = o.width;
      hints.video_height = o.height;
      const dvs::core::Recording rec = dvs::core::open_recording(gyro_log, hints);
      for (const auto& w : rec.warnings) {
        std::cerr << "dvs_synth: warning: " << w << "\n";
      }
      const auto& gyro = rec.log.gyro;
      made.emplace(o, scene, gyro, intended_sigma, near_scene);
      o.profile = "gyro-log:" + gyro_log;
    }
    dvs::video::synth::SynthClip& clip = *made;
    const std::filesystem::path dir = std::filesystem::path(out_dir) / name;
    std::filesystem::create_directories(dir);

    dvs::video::VideoWriter writer(dir / (name + ".mp4"), {o.width, o.height}, o.fps,
                                   dvs::video::parse_codec(codec));
    cv::Mat frame;
    double render_s = 0.0;
    for (int k = 0; k < clip.frame_count(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      clip.render(k, frame);
      render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      writer.write(frame);
    }
    writer.close();

    // Every file is written on one clock whose zero is the first frame's start: the .gcsv's
    // (Gyroflow's rule, and the video's own timestamps), the paper layout's and the truths', so a
    // path from any of them lines up with every truth file.
    const dvs::core::TimeNs t0 = clip.log().frames.front().t_start_ns;
    const dvs::core::SensorLog log = shifted(clip.log(), t0);
    dvs::core::GcsvWriteOptions g;
    g.id = "dvs_synth_" + name;
    g.frame_readout_time_ms = o.readout_ms;
    // The accelerometer in g, as the .gcsv format has it (ascale 1).
    std::vector<Eigen::Vector3d> accel_g;
    for (const auto& a : clip.accel()) {
      accel_g.push_back(a / 9.80665);
    }
    dvs::core::write_gcsv((dir / (name + ".gcsv")).string(), log, g, 0, accel_g);
    if (!lens_path.empty()) {
      dvs::core::write_lens_profile((dir / (name + ".lens.json")).string(),
                                    dvs::core::read_lens_profile(lens_path));
    }
    dvs::core::PaperWriteOptions p;
    p.frame_width = o.width;
    p.prefix = name + "_";
    dvs::core::write_paper_dataset(dir.string(), log, p);
    dvs::core::smoothing::write_pose_csv((dir / "intended.csv").string(),
                                         shifted(clip.intended_path(), t0));
    dvs::core::smoothing::write_pose_csv((dir / "intended_per_frame.csv").string(),
                                         shifted(clip.intended_at_frames(), t0));
    dvs::core::smoothing::write_pose_csv((dir / "camera.csv").string(),
                                         shifted(clip.camera_path(), t0));
    {
      std::ofstream tr(dir / "translation.csv");
      tr << "t_ns,x_m,y_m,z_m\n";
      char line[160];
      for (const auto& s : clip.translation_path()) {
        std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f\n",
                      static_cast<long long>(s.t_ns - t0), s.centre.x(), s.centre.y(),
                      s.centre.z());
        tr << line;
      }
      if (!tr) {
        throw std::runtime_error((dir / "translation.csv").string() + ": write failed");
      }
    }
    std::ostringstream near_json;
    if (const auto& np = clip.near_plane()) {
      near_json << "{\"depth_m\": " << np->depth_m << ", \"normal\": [0, 0, 1]"
                << ", \"half_width_m\": " << np->half_width_m
                << ", \"half_height_m\": " << np->half_height_m << ", \"extent\": " << o.near_extent
                << ", \"covers\": \"centred board, this fraction of the first view's width and "
                   "height\""
                << ", \"texture\": \""
                << json_escape(near_scene_path.empty()
                                   ? "the scene mirrored left-right, central 80% crop"
                                   : near_scene_path)
                << "\", \"texture_width\": " << np->texture_size.width
                << ", \"texture_height\": " << np->texture_size.height << "}";
    } else {
      near_json << "null";
    }

    const auto& k = clip.intrinsics();
    std::ofstream js(dir / "synth.json");
    js << "{\n  \"profile\": \"" << json_escape(o.profile) << "\",\n  \"seed\": " << o.seed
       << ",\n  \"width\": " << o.width << ",\n  \"height\": " << o.height
       << ",\n  \"fps\": " << o.fps << ",\n  \"frames\": " << clip.frame_count()
       << ",\n  \"duration_s\": " << o.duration_s << ",\n  \"fx\": " << k.fx
       << ",\n  \"fy\": " << k.fy << ",\n  \"cx\": " << k.cx << ",\n  \"cy\": " << k.cy
       << ",\n  \"readout_ms\": " << o.readout_ms << ",\n  \"exposure_ms\": " << o.exposure_ms
       << ",\n  \"gyro_hz\": " << o.gyro_hz << ",\n  \"gyro_noise_rad_s\": " << o.gyro_noise_rad_s
       << ",\n  \"gyro_bias_rad_s\": [" << o.gyro_bias_rad_s.x() << ", " << o.gyro_bias_rad_s.y()
       << ", " << o.gyro_bias_rad_s.z() << "],\n  \"ois\": " << (o.ois ? "true" : "false")
       << ",\n  \"ois_gain\": " << o.ois_gain
       << ",\n  \"translation_scale\": " << clip.translation_scale()
       << ",\n  \"near_plane\": " << near_json.str() << ",\n  \"lens\": \""
       << json_escape(clip.lens().describe()) << "\",\n  \"lens_profile\": \""
       << json_escape(lens_path) << "\",\n  \"gravity_roll_deg\": " << o.gravity_roll_deg
       << ",\n  \"up_world\": [" << clip.up_world().x() << ", " << clip.up_world().y() << ", "
       << clip.up_world().z() << "],\n  \"accel_noise_m_s2\": " << o.accel_noise_m_s2
       << ",\n  \"first_frame_ns\": " << log.frames.front().t_start_ns
       << ",\n  \"clock\": \"every file: time 0 = the first frame's start (the .gcsv's and the "
          "video's)\""
       << ",\n  \"scene\": \"" << json_escape(scene_path) << "\",\n  \"codec\": \""
       << writer.fourcc() << "\"\n}\n";
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "dvs_synth: %s: %d frames %dx%d, rendered in %.2f s (%.1f fps), %.2f s in all "
        "(%.1f fps with encoding and logs)\n",
        dir.string().c_str(), clip.frame_count(), o.width, o.height, render_s,
        clip.frame_count() / std::max(render_s, 1e-9), total,
        clip.frame_count() / std::max(total, 1e-9));
  } catch (const std::exception& e) {
    std::cerr << "dvs_synth: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
