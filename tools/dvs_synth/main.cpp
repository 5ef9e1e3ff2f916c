// dvs_synth: renders a shaky clip with exact ground truth (see PROFILES.md beside this file).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/lens/lens_profile.hpp"
#include "dvs/core/recording/recording.hpp"
#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/smoothing/pose_path.hpp"
#include "dvs/video/embedded_readers.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/synth/synth_clip.hpp"
#include "dvs/video/video_io.hpp"
#include "dvs/video/video_timestamps.hpp"
#include "options.hpp"

namespace {

// An MP4 or MOV file: where a camera stores its log inside the video (any other file is left to
// open_recording, whose message names the formats it looked for).
bool is_camera_video(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return (ext == ".mp4" || ext == ".mov") && std::filesystem::is_regular_file(path);
}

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

// Every file a run may write into DIR/NAME; those of an earlier run that this one does not write
// are removed at the end (NAME_ois.txt of an --ois run would otherwise be read as this clip's
// OIS).
std::vector<std::filesystem::path> owned_files(const std::filesystem::path& dir,
                                               const std::string& name) {
  std::vector<std::filesystem::path> files;
  for (const std::string& f :
       {name + ".mp4", name + ".gcsv", name + "_frame.txt", name + "_gyro.txt", name + "_ois.txt",
        name + ".lens.json", std::string("intended.csv"), std::string("intended_per_frame.csv"),
        std::string("camera.csv"), std::string("translation.csv"), std::string("synth.json")}) {
    files.push_back(dir / f);
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  dvs::synth_tool::Args args;
  if (const auto status = dvs::synth_tool::parse_args(argc, argv, args))
    return *status;
  dvs::video::synth::SynthOptions& o = args.synth;
  const std::string& name = args.name;
  const std::string& scene_path = args.scene_path;
  const std::string& near_scene_path = args.near_scene_path;
  const std::string& gyro_log = args.gyro_log;
  const std::string& lens_path = args.lens_path;
  const double intended_sigma = args.intended_sigma;
  try {
    const auto start = std::chrono::steady_clock::now();
    // The clip's files may be no input and replace an earlier run's only with -y: checked first.
    const std::filesystem::path dir = std::filesystem::path(args.out_dir) / name;
    std::vector<dvs::core::NamedPath> outputs;
    for (const auto& f : owned_files(dir, name)) {
      outputs.push_back({"output", f});
    }
    std::vector<dvs::core::NamedPath> inputs{{"--scene image", scene_path},
                                             {"--near-scene image", near_scene_path},
                                             {"--gyro-log", gyro_log},
                                             {"--gyro-calibration", args.gyro_calibration},
                                             {"--lens profile", lens_path}};
    for (const std::string& c : args.config_files) {
      inputs.push_back({"--config file", c});
    }
    dvs::core::check_distinct_files(inputs, outputs);
    if (std::filesystem::is_directory(dir)) {
      for (const auto& o : outputs) {
        dvs::core::check_output_target(o.path, args.overwrite);
      }
    }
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
    std::optional<dvs::core::LensProfile> lens_profile;
    if (!lens_path.empty()) {
      o.lens = dvs::video::lens_option(lens_path, o.width, o.height);
      lens_profile = dvs::core::read_lens_profile(lens_path);
    }
    std::optional<dvs::video::synth::SynthClip> made;
    if (gyro_log.empty()) {
      made.emplace(o, scene, near_scene);
    } else {
      // Any recording dvs reads, through the one loader (a calibration beside it, or named,
      // gives its axes and clock); only its physical gyro rates are used.
      dvs::core::RecordingHints hints;
      hints.calibration = args.gyro_calibration;
      if (dvs::core::detect_format(gyro_log) == dvs::core::RecordingFormat::kGcsv) {
        hints.video_frame_times_ns = {0};  // a .gcsv needs frame times; none are used here
      } else if (is_camera_video(gyro_log)) {
        // A log inside the video (GoPro GPMF) is placed on its frames' clock.
        hints.video_frame_times_ns = dvs::video::read_frame_times_ns(gyro_log);
      }
      hints.video_width = o.width;
      hints.video_height = o.height;
      // A camera's own MP4 (GoPro GPMF) is read as dvs_run reads it. Only its log is used, never
      // its picture, so a file the camera stabilized is accepted (its raw gyro, or the picture's
      // motion where the reader undoes the camera's stabilization).
      hints.embedded_readers = dvs::video::embedded_log_readers();
      hints.in_camera_stabilization = dvs::core::InCameraStabilization::kAccept;
      const dvs::core::Recording rec = dvs::core::open_recording(gyro_log, hints);
      for (const std::string& f : rec.files_read) {
        inputs.push_back({"file the --gyro-log is read from", f});
      }
      dvs::core::check_distinct_files(inputs, outputs);
      for (const auto& w : rec.warnings) {
        std::cerr << "dvs_synth: warning: " << w << "\n";
      }
      const auto& gyro = rec.log.gyro;
      made.emplace(o, scene, gyro, intended_sigma, near_scene);
      o.profile = "gyro-log:" + gyro_log;
    }
    dvs::video::synth::SynthClip& clip = *made;
    std::filesystem::create_directories(dir);
    const dvs::core::Overwrite policy = args.overwrite;
    std::vector<std::filesystem::path> written;
    const auto file = [&](const std::string& f) {
      written.push_back(dir / f);
      return (dir / f).string();
    };

    dvs::video::EncodeOptions encode;
    encode.codec = dvs::video::parse_codec(args.codec);
    encode.overwrite = policy;
    dvs::video::VideoWriter writer(file(name + ".mp4"), {o.width, o.height}, o.fps, encode);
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
    if (lens_profile) {
      g.lens_profile = name + ".lens.json";  // the profile written beside it, below
    }
    // The accelerometer in g, as the .gcsv format has it (ascale 1).
    std::vector<Eigen::Vector3d> accel_g;
    for (const auto& a : clip.accel()) {
      accel_g.push_back(a / 9.80665);
    }
    dvs::core::write_gcsv(file(name + ".gcsv"), log, g, 0, accel_g, policy);
    if (lens_profile) {
      dvs::core::write_lens_profile(file(name + ".lens.json"), *lens_profile, policy);
    }
    dvs::core::PaperWriteOptions p;
    p.frame_width = o.width;
    p.prefix = name + "_";
    p.overwrite = policy;
    dvs::core::write_paper_dataset(dir.string(), log, p);
    file(name + "_frame.txt");
    file(name + "_gyro.txt");
    if (!log.ois.empty()) {
      file(name + "_ois.txt");
    }
    dvs::core::smoothing::write_pose_csv(file("intended.csv"), shifted(clip.intended_path(), t0),
                                         policy);
    dvs::core::smoothing::write_pose_csv(file("intended_per_frame.csv"),
                                         shifted(clip.intended_at_frames(), t0), policy);
    dvs::core::smoothing::write_pose_csv(file("camera.csv"), shifted(clip.camera_path(), t0),
                                         policy);
    {
      std::string tr = "t_ns,x_m,y_m,z_m\n";
      char line[160];
      for (const auto& s : clip.translation_path()) {
        std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f\n",
                      static_cast<long long>(s.t_ns - t0), s.centre.x(), s.centre.y(),
                      s.centre.z());
        tr += line;
      }
      dvs::core::write_file_safely(file("translation.csv"), tr, policy);
    }
    using json = nlohmann::ordered_json;
    json near = nullptr;
    if (const auto& np = clip.near_plane()) {
      near = {
          {"depth_m", np->depth_m},
          {"normal", {0, 0, 1}},
          {"half_width_m", np->half_width_m},
          {"half_height_m", np->half_height_m},
          {"extent", o.near_extent},
          {"covers", "centred board, this fraction of the first view's width and height"},
          {"texture", near_scene_path.empty() ? "the scene mirrored left-right, central 80% crop"
                                              : near_scene_path},
          {"texture_width", np->texture_size.width},
          {"texture_height", np->texture_size.height}};
    }
    const auto& k = clip.intrinsics();
    const json meta = {
        {"profile", o.profile},
        {"seed", o.seed},
        {"width", o.width},
        {"height", o.height},
        {"fps", o.fps},
        {"frames", clip.frame_count()},
        {"duration_s", o.duration_s},
        {"fx", k.fx},
        {"fy", k.fy},
        {"cx", k.cx},
        {"cy", k.cy},
        {"readout_ms", o.readout_ms},
        {"exposure_ms", o.exposure_ms},
        {"gyro_hz", o.gyro_hz},
        {"gyro_noise_rad_s", o.gyro_noise_rad_s},
        {"gyro_bias_rad_s", {o.gyro_bias_rad_s.x(), o.gyro_bias_rad_s.y(), o.gyro_bias_rad_s.z()}},
        {"ois", o.ois},
        {"ois_gain", o.ois_gain},
        {"translation_scale", clip.translation_scale()},
        {"near_plane", near},
        {"lens", clip.lens().describe()},
        {"lens_profile", lens_path},
        {"gravity_roll_deg", o.gravity_roll_deg},
        {"up_world", {clip.up_world().x(), clip.up_world().y(), clip.up_world().z()}},
        {"accel_noise_m_s2", o.accel_noise_m_s2},
        {"first_frame_ns", log.frames.front().t_start_ns},
        {"clock", "every file: time 0 = the first frame's start (the .gcsv's and the video's)"},
        {"scene", scene_path},
        {"codec", writer.fourcc()}};
    dvs::core::write_file_safely(file("synth.json"), meta.dump(2) + "\n", policy);
    // The earlier run's files that this one did not write (its OIS log, its lens profile).
    for (const auto& f : owned_files(dir, name)) {
      if (std::find(written.begin(), written.end(), f) == written.end()) {
        std::filesystem::remove(f);
      }
    }
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "dvs_synth: %s: %d frames %dx%d, rendered in %.2f s (%.1f fps), %.2f s in all "
        "(%.1f fps with encoding and logs)\n",
        dir.string().c_str(), clip.frame_count(), o.width, o.height, render_s,
        clip.frame_count() / std::max(render_s, 1e-9), total,
        clip.frame_count() / std::max(total, 1e-9));
  } catch (const dvs::core::OutputRefused& e) {
    std::cerr << "dvs_synth: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dvs_synth: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
