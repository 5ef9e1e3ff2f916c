#include "options.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/optical_flow.hpp"
#include "dvs/video/video_io.hpp"

namespace dvs::run_tool {
namespace {

using tools::UsageError;

constexpr const char* kHelp = R"(usage: dvs_run INPUT -o OUTPUT.mp4 [options]
       dvs_run --phone DIR -o OUTPUT.mp4 [options]    (also --paper DIR)

INPUT is a video (its sensor log found beside it), a .gcsv or dvs sensor file with the video
beside it, or a recording folder (the paper's layout with its .mp4; a phone capture with
gyro.txt, framestamp.txt and frames/).

Stabilizes VIDEO with its gyro (and OIS) log: decode -> flow (DIS, fwd+bwd, OIS removed) ->
model -> virtual pose -> rolling-shutter mesh -> remap + crop -> encode. The output keeps the
input's frame count, timestamps (variable frame rate included), audio and other streams,
metadata and rotation tag; 10-bit input gives 10-bit output. Every output is written under a
unique temporary name in its folder and renamed only when complete; an interrupted or failed run
(Ctrl-C, full disk) leaves existing files as they were.

Sensor data (first match wins when no flag is given, looked for beside the video:
STEM.sensors.csv, STEM.csv, STEM.gcsv, a paper-layout folder, a phone capture):
  --sensors PATH        the sensor log: a .gcsv, a dvs-sensors CSV or a recording folder
  --sensors-csv FILE, --gcsv FILE, --paper DIR, --phone DIR
                        the same, with the format named
  --calibration FILE    time offset, readout, axis map, intrinsics and frame rows as dvs_sync
                        writes them (default: STEM.calib.txt beside the video or log, or
                        dvs.calib.txt in the recording's folder)
  --no-calibration      do not look for one
  --time-offset-ms MS   added to every sensor time (sensor clock -> frame clock), within +-1e7,
                        overriding the calibration (0); "auto" estimates it with the core's time
                        sync on KLT tracks of the first 90 frames (offsets within +-200 ms),
                        applied only when the fit measured one, as dvs_sync judges it (else
                        refused, naming why)
  --readout-ms MS       rolling-shutter readout in [0, 1000], overriding the log and the
                        calibration; at most one frame period of the video
  --focal PX            the camera's focal length in video pixels, in [1, 1e6] and a horizontal
                        field of view of 1..179 deg on the video (default: the log's or the
                        calibration's intrinsics, else width / 1.27 with a warning)
  --camera-fov-deg D    alternatively: the camera's horizontal field of view, in [1, 179]
  --lens FILE           the camera's lens: a Gyroflow lens profile (.json; opencv_fisheye or
                        opencv_standard), scaled to the video (same aspect ratio); replaces the
                        pinhole focal length. Default: the .json file the log's lensprofile key
                        names beside it, if any (dvs_synth writes one), else the pinhole
  --lens-output NAME    pinhole (undistorted output, default) | same (keep the lens's look)
  --orientation STR     the log's axes as a Gyroflow orientation string (letter i = the column
                        feeding Gyroflow's axis i: x up, y left, z back; lowercase negated):
                        yxz = physical camera-frame rates, XYZ = a landscape phone's axes
  --allow-partial       when the gyro does not reach some frames at all (it starts after or ends
                        before their readout, by more than half a frame interval), stabilize and
                        write the others (default: refuse, naming them). A log that ends with
                        the video needs no flag: the look-ahead shrinks over its last second.
                        Also a truncated video (fewer frames than its container reports):
                        stabilize the frames it holds (default: refuse, naming both counts)

Stabilizer:
  --predictor NAME      learned | exponential | gaussian | none (learned)
  --weights FILE        weight file (default: $DVS_WEIGHTS, else dvs_default.dvsw in
                        ../share/dvs beside the executable, the executable's folder, the
                        installed share/dvs, or the source weights/ for a build-tree dvs_run)
  --sensor-only         run the model without flow (zero flow code; no DIS)
  --eis-tau-ms MS       time constant of the exponential (EIS) predictor, 10..10000 (400)
  --eis-lookahead-ms MS its look-ahead, 0..1000 (400); bench/real_motion/real_motion_eval.sh
                        tunes both for a kept FOV (1200 / 400 won on its real-motion train split)
  --gaussian-sigma-ms MS  the gaussian predictor: an online Gaussian smoother (local linear fit
                        over the last 3 sigma and the look-ahead), sigma 10..5000 (300, tuned
                        like the EIS at a 400 ms look-ahead)
  --gaussian-lookahead-ms MS  its look-ahead, 0..2000 (400); dvs_run holds that much video
  --soft-threshold X    shrink each step's |dq.xyz| by X, in [0, 0.1] (docs/architecture.md
                        4.7); default: the value stored in the weights by dvs_train (0.0006,
                        the reference's, if none)
  --model-warmup N      run the model N steps of 40 ms on the sensor data before the first
                        frame, so that its state has settled when the video starts, 0..1000 (25)
  --zoom Z              crop factor of the virtual camera, >= 1 (1.15)
  --fov-deg D           alternatively: the output's horizontal field of view in degrees, above 1
                        and at most the input's
  --no-crop-limit       let the virtual camera leave the crop margin
  --horizon-lock [DEG]  keep the output's roll level (or at DEG, in [-45, 45]) against gravity
                        from the accelerometer fused with the gyro (needs ax,ay,az in the log);
                        within the crop margin: where the roll needed exceeds it, the lock
                        yields smoothly and comes back when the margin allows; refused at
                        --zoom 1, which leaves no margin (unless --no-crop-limit)
  --mesh RxC            warp mesh vertices, 2..256 each (12x12)
  --fixed-point         integer Q2.30 / Q20.12 rotation pipeline (default: double)
  --flow-preset NAME    ultrafast | fast | medium (ultrafast)
  --flow-width W        DIS working width, 32..4096 (480)

Output (no output may be an input or another output: refused with exit status 2):
  -o, --output FILE     stabilized video (required); the container follows the extension
                        (.mp4, .mov, .mkv)
  -y, --overwrite       replace outputs that exist (default: refuse, exit status 2)
  -n                    never replace an existing file (exit status 2 when one exists); not
                        with -y
  --codec NAME          h264 (libx264, default) | hevc (libx265) | mp4v (MPEG-4 part 2)
  --crf N               constant rate factor, 0..51 (h264 20, hevc 24)
  --preset NAME         x264 / x265 preset, ultrafast .. veryslow (veryfast)
  --bitrate RATE        average bit rate instead of CRF, e.g. 8M or 2500k (not with --crf)
  --pix-fmt NAME        yuv420p | yuv420p10le (default: 10-bit for 10-bit input, else 8-bit;
                        mp4v: 8-bit only)
  --path-csv FILE       camera path: t_ns, real and virtual quaternions per frame
  --side-by-side FILE   input | output video at half size (same encoder settings)
  --plot FILE.png       real vs virtual rotation per axis
  --threads N           OpenCV worker threads, 0..1024 (0 = OpenCV's default); 1 also runs
                        decode, render and encode on the main thread
  --max-frames N        stop after N frames (N >= 1)
  --profile             per-stage time breakdown at the end
  --quiet               no progress line
)";

// "8M", "2500k", "800000" -> bit/s.
long long parse_bitrate(const std::string& v) {
  std::string num = v;
  double mult = 1.0;
  if (!num.empty() && (num.back() == 'k' || num.back() == 'K' || num.back() == 'M')) {
    mult = num.back() == 'M' ? 1e6 : 1e3;
    num.pop_back();
  }
  if (!tools::number_in(1e4 / mult, 1e10 / mult)(num).empty()) {
    throw UsageError("--bitrate: expected 10k .. 10000M, got '" + v + "'");
  }
  return std::llround(std::stod(num) * mult);
}

// An unknown codec name is refused later, where it is parsed (main).
bool is_mp4v(const std::string& codec) {
  try {
    return video::parse_codec(codec) == video::Codec::kMp4v;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

bool is_number(std::string text) {
  return tools::number_in(-1e300, 1e300)(text).empty();
}

int mesh_side(const std::string& v, const std::string& part) {
  std::string text = part;
  if (!tools::integer_in(2, 256)(text).empty()) {
    throw UsageError("--mesh: expected RxC, rows and columns 2..256, got '" + v + "'");
  }
  return std::stoi(text);
}

}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  using tools::add_number;
  CLI::App app;
  tools::configure(app, "dvs_run", kHelp);
  app.add_option("INPUT", a.input);
  app.add_option("-o,--output", a.output);
  // The sensor log under its five names: one of them at most.
  using F = core::RecordingFormat;
  const std::vector<std::pair<std::string, F>> sensor_names{{"--sensors", F::kAuto},
                                                            {"--sensors-csv", F::kPlainCsv},
                                                            {"--gcsv", F::kGcsv},
                                                            {"--paper", F::kPaperDataset},
                                                            {"--phone", F::kPhoneCapture}};
  std::vector<std::string> sensor_values(sensor_names.size());
  for (std::size_t i = 0; i < sensor_names.size(); ++i) {
    app.add_option(sensor_names[i].first, sensor_values[i]);
  }
  app.add_option("--calibration", a.hints.calibration);
  bool no_calibration = false;
  app.add_flag("--no-calibration", no_calibration);
  std::string time_offset, orientation, mesh, bitrate;
  app.add_option("--time-offset-ms", time_offset);
  std::optional<double> readout_ms;
  add_number(app, "--readout-ms", readout_ms, 0, 1000);
  add_number(app, "--focal", a.hints.focal_px, 1, 1e6);
  add_number(app, "--camera-fov-deg", a.hints.fov_deg, 1, 179);
  app.add_option("--lens", a.lens);
  app.add_option("--lens-output", a.lens_output);
  app.add_option("--orientation", orientation);
  app.add_flag("--allow-partial", a.allow_partial);
  app.add_option("--predictor", a.predictor);
  app.add_option("--weights", a.weights);
  app.add_flag("--sensor-only", a.sensor_only);
  add_number(app, "--soft-threshold", a.soft_threshold, 0, 0.1);
  add_number(app, "--model-warmup", a.warmup_steps, 0, 1000);
  add_number(app, "--eis-tau-ms", a.eis_tau_ms, 10, 10000);
  add_number(app, "--eis-lookahead-ms", a.eis_lookahead_ms, 0, 1000);
  add_number(app, "--gaussian-sigma-ms", a.gaussian_sigma_ms, 10, 5000);
  add_number(app, "--gaussian-lookahead-ms", a.gaussian_lookahead_ms, 0, 2000);
  add_number(app, "--zoom", a.zoom, 1, 4);
  add_number(app, "--fov-deg", a.fov_deg, 1, 179);
  bool no_crop_limit = false;
  app.add_flag("--no-crop-limit", no_crop_limit);
  // An optional value: "--horizon-lock" alone holds the horizon level. CLI11 also takes a
  // following INPUT as the value; the check below gives it back.
  std::string horizon_deg;
  CLI::Option* horizon = app.add_option("--horizon-lock", horizon_deg)->expected(0, 1);
  app.add_option("--mesh", mesh);
  app.add_flag("--fixed-point", a.fixed);
  app.add_option("--flow-preset", a.flow_preset);
  add_number(app, "--flow-width", a.flow_width, 32, 4096);
  bool yes = false, never = false;
  app.add_flag("-y,--overwrite", yes);
  app.add_flag("-n", never);
  app.add_option("--codec", a.codec);
  add_number(app, "--crf", a.crf, 0, 51);
  app.add_option("--preset", a.preset);
  app.add_option("--bitrate", bitrate);
  app.add_option("--pix-fmt", a.pix_fmt);
  app.add_option("--path-csv", a.path_csv);
  app.add_option("--side-by-side", a.side_by_side);
  app.add_option("--plot", a.plot);
  add_number(app, "--threads", a.threads, 0, 1024);
  add_number(app, "--max-frames", a.max_frames, 1, 1e12);
  app.add_flag("--profile", a.profile);
  app.add_flag("--quiet", a.quiet);
  return tools::parse(app, argc, argv, [&] {
    for (std::size_t i = 0; i < sensor_names.size(); ++i) {
      if (app.count(sensor_names[i].first) == 0) {
        continue;
      }
      if (!a.hints.sensors.empty()) {
        throw UsageError(sensor_names[i].first + ": the sensor log is already " + a.hints.sensors);
      }
      a.hints.sensors = sensor_values[i];
      a.hints.format = sensor_names[i].second;
    }
    a.hints.find_calibration = !no_calibration;
    a.config_files = tools::config_files(app);
    // A flag's true / false, as the help promises (a --config file's horizon-lock = true): level,
    // or no lock.
    if (horizon->count() > 0 && horizon_deg != "false") {
      std::string degrees = horizon_deg == "true" ? std::string() : horizon_deg;
      if (!degrees.empty() && !is_number(degrees) && a.input.empty()) {
        a.input = horizon_deg;  // "--horizon-lock INPUT": the word is the video, the roll level
        degrees.clear();
      }
      if (!degrees.empty()) {
        if (const std::string why = tools::number_in(-45, 45)(degrees); !why.empty()) {
          throw UsageError("--horizon-lock: " + why + " (the roll to hold, in degrees)");
        }
      }
      a.horizon_lock = degrees;
    }
    try {
      video::lens_output_option(a.lens_output);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    a.crop_limit = !no_crop_limit;
    if (a.horizon_lock && a.crop_limit && !a.fov_deg && !(a.zoom > 1.0)) {
      // The lock turns the picture within the crop margin; at zoom 1 there is none, so it would
      // either never act or (as it did) act at full strength with black corners.
      throw UsageError(
          "--horizon-lock needs a crop margin to turn the picture in, and --zoom 1 leaves none "
          "(every levelled frame would show black corners); give --zoom above 1 (default 1.15), "
          "or --no-crop-limit to accept the corners");
    }
    if (time_offset == "auto") {
      a.auto_sync = true;
    } else if (!time_offset.empty()) {
      std::string v = time_offset;
      if (!tools::number_in(-1e7, 1e7)(v).empty()) {
        throw UsageError(
            "--time-offset-ms: expected \"auto\" or a number of ms in [-1e7, 1e7], "
            "got '" +
            time_offset + "'");
      }
      a.hints.time_offset_ns = std::llround(std::stod(v) * 1e6);
    }
    if (readout_ms) {
      a.hints.readout_ns = std::llround(*readout_ms * 1e6);
    }
    if (!orientation.empty()) {
      try {
        a.hints.axis_map = core::camera_map_from_orientation(orientation);
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--orientation: ") + e.what());
      }
    }
    if (!a.predictor.empty() && a.predictor != "learned" && a.predictor != "exponential" &&
        a.predictor != "eis" && a.predictor != "gaussian" && a.predictor != "none") {
      throw UsageError("--predictor: expected learned, exponential, gaussian or none, got '" +
                       a.predictor + "'");
    }
    if (!mesh.empty()) {
      const auto x = mesh.find('x');
      if (x == std::string::npos) {
        throw UsageError("--mesh: expected RxC, got '" + mesh + "'");
      }
      a.mesh_rows = mesh_side(mesh, mesh.substr(0, x));
      a.mesh_cols = mesh_side(mesh, mesh.substr(x + 1));
    }
    try {
      video::parse_flow_preset(a.flow_preset);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--flow-preset: ") + e.what());
    }
    if (yes && never) {
      throw UsageError("-y and -n contradict each other");
    }
    a.overwrite = yes     ? core::Overwrite::kYes
                  : never ? core::Overwrite::kNever
                          : core::Overwrite::kRefuse;
    if (!bitrate.empty()) {
      a.bitrate = parse_bitrate(bitrate);
    }
    if (!a.pix_fmt.empty() && a.pix_fmt != "yuv420p" && a.pix_fmt != "yuv420p10le") {
      throw UsageError("--pix-fmt: expected yuv420p or yuv420p10le, got '" + a.pix_fmt + "'");
    }
    // Options the encoder would ignore are refused (issue 32: nothing silently ignored); those
    // of mp4v's own (a CRF, a preset) are the video layer's check_video_output.
    if (a.crf >= 0 && a.bitrate > 0) {
      throw UsageError(
          "--crf and --bitrate contradict each other: the encoder takes one rate "
          "control, a constant rate factor or an average bit rate; give one");
    }
    if (a.pix_fmt == "yuv420p10le" && is_mp4v(a.codec)) {
      throw UsageError(
          "--pix-fmt yuv420p10le does not apply to --codec mp4v (MPEG-4 part 2 is "
          "8-bit only); use --codec h264 or hevc for 10-bit output");
    }
    if (a.input.empty() && !a.hints.sensors.empty() &&
        std::filesystem::is_directory(a.hints.sensors)) {
      a.input = a.hints.sensors;  // --phone DIR / --paper DIR: the folder is the recording
    }
    if (a.input.empty()) {
      throw UsageError("no input video");
    }
    if (a.output.empty()) {
      throw UsageError("no output: give -o FILE");
    }
  });
}

}  // namespace dvs::run_tool
