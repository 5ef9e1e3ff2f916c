// dvs_run: stabilizes a video with its sensor logs (design.md §4). A thin front over
// dvs::core::online::OnlineStabilizer and dvs::video::run_stabilizer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "dvs/core/online/online_stabilizer.hpp"
#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/engine/io/weights_file.hpp"
#include "dvs/video/lens_options.hpp"
#include "dvs/video/output_file.hpp"
#include "dvs/video/run_pipeline.hpp"
#include "dvs/video/run_time_sync.hpp"
#include "dvs/video/video_probe.hpp"
#include "dvs/video/video_recording.hpp"

namespace {

namespace fs = std::filesystem;
using dvs::core::TimeNs;

const char* kUsage = R"(usage: dvs_run INPUT -o OUTPUT.mp4 [options]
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
  --time-offset-ms MS   added to every sensor time (sensor clock -> frame clock), overriding the
                        calibration (0); "auto" estimates it with the core's time sync on KLT
                        tracks of the first 90 frames (offsets within +-200 ms)
  --readout-ms MS       rolling-shutter readout, overriding the log and the calibration
  --focal PX            the camera's focal length in video pixels (default: the log's or the
                        calibration's intrinsics, else width / 1.27 with a warning)
  --camera-fov-deg D    alternatively: the camera's horizontal field of view
  --lens FILE           the camera's lens: a Gyroflow lens profile (.json; opencv_fisheye or
                        opencv_standard), scaled to the video (same aspect ratio); replaces the
                        pinhole focal length
  --lens-output NAME    pinhole (undistorted output, default) | same (keep the lens's look)
  --orientation STR     the log's axes as a Gyroflow orientation string (letter i = the column
                        feeding Gyroflow's axis i: x up, y left, z back; lowercase negated):
                        yxz = physical camera-frame rates, XYZ = a landscape phone's axes
  --allow-partial       when the sensor data does not cover the whole video, stabilize and write
                        only the frames it covers (default: refuse, saying how much is missing)

Stabilizer:
  --predictor NAME      learned | exponential | none (learned when weights exist, else
                        exponential with a note)
  --weights FILE        weight file (default: the bundled weights/dvs_default.dvsw)
  --sensor-only         run the model without flow (zero flow code; no DIS)
  --soft-threshold X    shrink each step's |dq.xyz| by X (design 4.7); default: the value stored
                        in the weights by dvs_train (0.0006, the reference's, if none)
  --zoom Z              crop factor of the virtual camera, >= 1 (1.15)
  --fov-deg D           alternatively: the output's horizontal field of view in degrees
  --no-crop-limit       let the virtual camera leave the crop margin
  --horizon-lock [DEG]  keep the output's roll level (or at DEG, within +-45) against gravity
                        from the accelerometer fused with the gyro (needs ax,ay,az in the log);
                        within the crop margin: where the roll needed exceeds it, the lock
                        yields smoothly and comes back when the margin allows
  --mesh RxC            warp mesh vertices (12x12)
  --fixed-point         integer Q2.30 / Q20.12 rotation pipeline (default: double)
  --flow-preset NAME    ultrafast | fast | medium (ultrafast)
  --flow-width W        DIS working width (480)

Output (no output may be an input or another output: refused with exit status 2):
  -o, --output FILE     stabilized video (required); the container follows the extension
                        (.mp4, .mov, .mkv)
  -y, --overwrite       replace outputs that exist (default: refuse, exit status 2)
  -n                    never replace an existing file (exit status 2 when one exists)
  --codec NAME          h264 (libx264, default) | hevc (libx265) | mp4v (MPEG-4 part 2)
  --crf N               constant rate factor, 0..51 (h264 20, hevc 24)
  --preset NAME         x264 / x265 preset, ultrafast .. veryslow (veryfast)
  --bitrate RATE        average bit rate instead of CRF, e.g. 8M or 2500k
  --pix-fmt NAME        yuv420p | yuv420p10le (default: 10-bit for 10-bit input, else 8-bit)
  --path-csv FILE       camera path: t_ns, real and virtual quaternions per frame
  --side-by-side FILE   input | output video at half size (same encoder settings)
  --plot FILE.png       real vs virtual rotation per axis
  --threads N           OpenCV worker threads (0 = OpenCV's default); 1 also runs decode,
                        render and encode on the main thread
  --max-frames N        stop after N frames
  --profile             per-stage time breakdown at the end
  --quiet               no progress line
  -h, --help            this text
)";

struct Args {
  std::string input, output, predictor, weights, codec = "h264", flow_preset = "ultrafast";
  std::string path_csv, side_by_side, plot;
  std::string preset, pix_fmt;
  std::string lens, lens_output = "pinhole";
  std::optional<std::string> horizon_lock;  // the DEG value ("" = level)
  int crf = -1;
  long long bitrate = 0;
  dvs::video::Overwrite overwrite = dvs::video::Overwrite::kRefuse;
  dvs::core::RecordingHints hints;
  bool allow_partial = false, sensor_only = false, fixed = false, profile = false, quiet = false;
  bool crop_limit = true;
  bool auto_sync = false;
  double zoom = 1.15;
  std::optional<double> fov_deg;
  std::optional<double> soft_threshold;
  int mesh_rows = 12, mesh_cols = 12, threads = -1, flow_width = 480;
  long max_frames = -1;
};

double to_double(const std::string& key, const std::string& v) {
  try {
    std::size_t pos = 0;
    const double d = std::stod(v, &pos);
    if (pos == v.size() && std::isfinite(d))
      return d;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument(key + ": expected a number, got '" + v + "'");
}

long to_long(const std::string& key, const std::string& v) {
  const double d = to_double(key, v);
  if (d != std::floor(d))
    throw std::invalid_argument(key + ": expected an integer, got " + v);
  return static_cast<long>(d);
}

// "8M", "2500k", "800000" -> bit/s.
long long parse_bitrate(const std::string& v) {
  std::string num = v;
  double mult = 1.0;
  if (!num.empty() && (num.back() == 'k' || num.back() == 'K' || num.back() == 'M')) {
    mult = num.back() == 'M' ? 1e6 : 1e3;
    num.pop_back();
  }
  const double d = to_double("--bitrate", num) * mult;
  if (!(d >= 1e4 && d <= 1e10))
    throw std::invalid_argument("--bitrate: expected 10k .. 10000M, got " + v);
  return static_cast<long long>(std::llround(d));
}

Args parse(int argc, char** argv) {
  Args a;
  const std::map<std::string, int> takes_value{
      {"-o", 1},           {"--output", 1},      {"--sensors-csv", 1},    {"--gcsv", 1},
      {"--paper", 1},      {"--phone", 1},       {"--time-offset-ms", 1}, {"--readout-ms", 1},
      {"--focal", 1},      {"--orientation", 1}, {"--predictor", 1},      {"--weights", 1},
      {"--sensors", 1},    {"--calibration", 1}, {"--camera-fov-deg", 1}, {"--zoom", 1},
      {"--fov-deg", 1},    {"--mesh", 1},        {"--flow-preset", 1},    {"--flow-width", 1},
      {"--codec", 1},      {"--path-csv", 1},    {"--side-by-side", 1},   {"--plot", 1},
      {"--threads", 1},    {"--max-frames", 1},  {"--soft-threshold", 1}, {"--crf", 1},
      {"--preset", 1},     {"--bitrate", 1},     {"--pix-fmt", 1},        {"--lens", 1},
      {"--lens-output", 1}};
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "-h" || key == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    }
    if (key.rfind("-", 0) != 0) {
      if (!a.input.empty())
        throw std::invalid_argument("more than one input video: " + key);
      a.input = key;
      continue;
    }
    std::string v;
    if (takes_value.count(key)) {
      if (i + 1 >= argc)
        throw std::invalid_argument(key + " needs a value");
      v = argv[++i];
    }
    if (key == "--horizon-lock") {
      // An optional value: the next word when it is a number.
      a.horizon_lock = "";
      if (i + 1 < argc) {
        const std::string next = argv[i + 1];
        char* end = nullptr;
        std::strtod(next.c_str(), &end);
        if (!next.empty() && end == next.c_str() + next.size())
          a.horizon_lock = argv[++i];
      }
      dvs::video::horizon_lock_option(*a.horizon_lock);  // refuses a bad value now
      continue;
    }
    if (key == "-o" || key == "--output")
      a.output = v;
    else if (key == "--lens")
      a.lens = v;
    else if (key == "--lens-output") {
      dvs::video::lens_output_option(v);
      a.lens_output = v;
    } else if (key == "--sensors" || key == "--sensors-csv" || key == "--gcsv" ||
               key == "--paper" || key == "--phone") {
      if (!a.hints.sensors.empty())
        throw std::invalid_argument(key + ": the sensor log is already " + a.hints.sensors);
      a.hints.sensors = v;
      using F = dvs::core::RecordingFormat;
      a.hints.format = key == "--sensors-csv" ? F::kPlainCsv
                       : key == "--gcsv"      ? F::kGcsv
                       : key == "--paper"     ? F::kPaperDataset
                       : key == "--phone"     ? F::kPhoneCapture
                                              : F::kAuto;
    } else if (key == "--calibration")
      a.hints.calibration = v;
    else if (key == "--no-calibration")
      a.hints.find_calibration = false;
    else if (key == "--time-offset-ms" && v == "auto")
      a.auto_sync = true;
    else if (key == "--time-offset-ms") {
      const double offset = to_double(key, v);
      if (!(std::abs(offset) <= 1e7))
        throw std::invalid_argument("--time-offset-ms must be within +-1e7 ms, got " + v);
      a.hints.time_offset_ns = static_cast<TimeNs>(std::llround(offset * 1e6));
    } else if (key == "--readout-ms") {
      const double r = to_double(key, v);
      if (!(r >= 0.0 && r <= 1000.0))
        throw std::invalid_argument("--readout-ms must be in [0, 1000], got " + v);
      a.hints.readout_ns = static_cast<TimeNs>(std::llround(r * 1e6));
    } else if (key == "--focal") {
      a.hints.focal_px = to_double(key, v);
      if (!(*a.hints.focal_px >= 1.0 && *a.hints.focal_px <= 1e6))
        throw std::invalid_argument("--focal must be in [1, 1e6] px, got " + v);
    } else if (key == "--camera-fov-deg") {
      a.hints.fov_deg = to_double(key, v);
      if (!(*a.hints.fov_deg > 1.0 && *a.hints.fov_deg < 179.0))
        throw std::invalid_argument("--camera-fov-deg must be in (1, 179), got " + v);
    } else if (key == "--orientation") {
      try {
        a.hints.axis_map = dvs::core::camera_map_from_orientation(v);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--orientation: ") + e.what());
      }
    } else if (key == "--allow-partial")
      a.allow_partial = true;
    else if (key == "--predictor")
      a.predictor = v;
    else if (key == "--weights")
      a.weights = v;
    else if (key == "--sensor-only")
      a.sensor_only = true;
    else if (key == "--soft-threshold") {
      a.soft_threshold = to_double(key, v);
      if (!(*a.soft_threshold >= 0.0 && *a.soft_threshold <= 0.1))
        throw std::invalid_argument("--soft-threshold must be in [0, 0.1], got " + v);
    } else if (key == "--zoom")
      a.zoom = to_double(key, v);
    else if (key == "--fov-deg")
      a.fov_deg = to_double(key, v);
    else if (key == "--no-crop-limit")
      a.crop_limit = false;
    else if (key == "--mesh") {
      const auto x = v.find('x');
      if (x == std::string::npos)
        throw std::invalid_argument("--mesh: expected RxC, got " + v);
      a.mesh_rows = static_cast<int>(to_long(key, v.substr(0, x)));
      a.mesh_cols = static_cast<int>(to_long(key, v.substr(x + 1)));
      if (a.mesh_rows < 2 || a.mesh_cols < 2 || a.mesh_rows > 256 || a.mesh_cols > 256)
        throw std::invalid_argument("--mesh: rows and columns must be 2..256, got " + v);
    } else if (key == "--fixed-point")
      a.fixed = true;
    else if (key == "--flow-preset")
      a.flow_preset = v;
    else if (key == "--flow-width")
      a.flow_width = static_cast<int>(to_long(key, v));
    else if (key == "--codec")
      a.codec = v;
    else if (key == "--crf") {
      a.crf = static_cast<int>(to_long(key, v));
      if (a.crf < 0 || a.crf > 51)
        throw std::invalid_argument("--crf must be 0..51, got " + v);
    } else if (key == "--preset")
      a.preset = v;
    else if (key == "--bitrate")
      a.bitrate = parse_bitrate(v);
    else if (key == "--pix-fmt") {
      if (v != "yuv420p" && v != "yuv420p10le")
        throw std::invalid_argument("--pix-fmt: expected yuv420p or yuv420p10le, got " + v);
      a.pix_fmt = v;
    } else if (key == "-y" || key == "--overwrite")
      a.overwrite = dvs::video::Overwrite::kYes;
    else if (key == "-n")
      a.overwrite = dvs::video::Overwrite::kNever;
    else if (key == "--path-csv")
      a.path_csv = v;
    else if (key == "--side-by-side")
      a.side_by_side = v;
    else if (key == "--plot")
      a.plot = v;
    else if (key == "--threads")
      a.threads = static_cast<int>(to_long(key, v));
    else if (key == "--max-frames")
      a.max_frames = to_long(key, v);
    else if (key == "--profile")
      a.profile = true;
    else if (key == "--quiet")
      a.quiet = true;
    else
      throw std::invalid_argument("unknown option " + key + " (see --help)");
  }
  if (a.input.empty() && !a.hints.sensors.empty() && std::filesystem::is_directory(a.hints.sensors))
    a.input = a.hints.sensors;  // --phone DIR / --paper DIR: the folder is the recording
  if (a.input.empty())
    throw std::invalid_argument("no input video (see --help)");
  if (a.output.empty())
    throw std::invalid_argument("no output: give -o FILE (see --help)");
  if (!(a.zoom >= 1.0 && a.zoom <= 4.0))
    throw std::invalid_argument("--zoom must be in [1, 4]");
  return a;
}

// weights/dvs_default.dvsw (or default.dvsw), or the only .dvsw in weights/; empty when there is
// none.
std::string bundled_weights() {
  const fs::path dir = DVS_WEIGHTS_DIR;
  for (const char* name : {"dvs_default.dvsw", "default.dvsw"}) {
    if (fs::is_regular_file(dir / name))
      return (dir / name).string();
  }
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".dvsw")
      found.push_back(e.path());
  }
  return found.size() == 1 ? found.front().string() : std::string();
}

std::unique_ptr<dvs::core::online::VirtualPosePredictor> make_predictor(const Args& a) {
  std::string name = a.predictor;
  std::string weights = a.weights;
  if (name.empty() || name == "learned") {
    if (weights.empty())
      weights = bundled_weights();
    if (weights.empty()) {
      if (name == "learned") {
        throw std::runtime_error("--predictor learned: no weight file given and none bundled in " +
                                 std::string(DVS_WEIGHTS_DIR));
      }
      std::cerr << "dvs_run: no bundled weights in " << DVS_WEIGHTS_DIR
                << "; using the exponential (EIS) baseline\n";
      name = "exponential";
    } else {
      name = "learned";
    }
  }
  if (name == "learned") {
    try {
      std::optional<dvs::core::OutputOptions> output;
      if (a.soft_threshold)
        output = dvs::core::OutputOptions{*a.soft_threshold};
      return dvs::core::online::LearnedPredictor::load(weights, a.sensor_only, output);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("bad weights file: ") + e.what());
    }
  }
  if (name == "exponential" || name == "eis") {
    return std::make_unique<dvs::core::online::ExponentialPredictor>();
  }
  if (name == "none")
    return std::make_unique<dvs::core::online::RealPosePredictor>();
  throw std::invalid_argument("--predictor: expected learned, exponential or none, got " + name);
}

std::string ms(TimeNs ns) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f ms", static_cast<double>(ns) / 1e6);
  return b;
}

// Which frames the gyro covers from their first row to centre + look-ahead.
void check_coverage(const dvs::core::SensorLog& log, TimeNs lookahead, long video_frames,
                    bool allow_partial, dvs::video::RunOptions& ro) {
  const auto& g = log.gyro;
  const auto& f = log.frames;
  if (video_frames > 0 && static_cast<long>(f.size()) != video_frames) {
    std::cerr << "dvs_run: note: the container reports " << video_frames
              << " frames, the sensor log times " << f.size() << "\n";
  }
  const TimeNs missing_start = std::max<TimeNs>(0, g.front().t_ns - f.front().t_start_ns);
  const TimeNs missing_end = std::max<TimeNs>(0, f.back().centre_ns() + lookahead - g.back().t_ns);
  if (missing_start == 0 && missing_end == 0)
    return;
  long first = 0;
  while (first < static_cast<long>(f.size()) &&
         f[static_cast<std::size_t>(first)].t_start_ns < g.front().t_ns)
    ++first;
  long last = static_cast<long>(f.size());
  while (last > first &&
         f[static_cast<std::size_t>(last - 1)].centre_ns() + lookahead > g.back().t_ns)
    --last;
  const std::string what = "the gyro (" + ms(g.front().t_ns) + " .. " + ms(g.back().t_ns) +
                           ") does not cover the video: " + ms(missing_start) +
                           " missing before the first frame, " + ms(missing_end) +
                           " after the last frame's centre + look-ahead; frames " +
                           std::to_string(first) + ".." + std::to_string(last - 1) + " of " +
                           std::to_string(f.size()) + " are covered";
  if (!allow_partial || last <= first) {
    throw std::runtime_error(log.source + ": " + what +
                             (last <= first ? "" : " (--allow-partial stabilizes those)"));
  }
  std::cerr << "dvs_run: " << log.source << ": " << what << "; writing only those\n";
  ro.first_frame = first;
  ro.frame_count = last - first;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    if (a.threads >= 0)
      cv::setNumThreads(a.threads);
    // Outputs are checked before anything is read or computed: none may be an input or another
    // output, each must be creatable, and existing ones are kept unless -y.
    const std::vector<dvs::video::NamedPath> outputs{{"-o output", a.output},
                                                     {"--side-by-side output", a.side_by_side},
                                                     {"--path-csv output", a.path_csv},
                                                     {"--plot output", a.plot}};
    std::vector<dvs::video::NamedPath> inputs{{"input", a.input},
                                              {"sensor log", a.hints.sensors},
                                              {"--calibration input", a.hints.calibration},
                                              {"--weights input", a.weights},
                                              {"--lens input", a.lens}};
    dvs::video::check_distinct_files(inputs, outputs);
    for (const auto& o : outputs) {
      if (!o.path.empty())
        dvs::video::check_output_target(o.path, a.overwrite);
    }
    // The encoder settings too (container for the extension, encoder, preset, pixel format).
    dvs::video::EncodeOptions encode;
    encode.codec = dvs::video::parse_codec(a.codec);
    encode.crf = a.crf;
    encode.preset = a.preset;
    encode.bitrate = a.bitrate;
    encode.pix_fmt = a.pix_fmt;
    encode.overwrite = a.overwrite;
    dvs::video::check_video_output(a.output, encode);
    if (!a.side_by_side.empty())
      dvs::video::check_video_output(a.side_by_side, encode);
    dvs::video::VideoRecording vr = dvs::video::open_video_recording(a.input, a.hints);
    if (!vr.has_frames()) {
      throw std::runtime_error(a.input + ": the recording has no video or frame images (" +
                               vr.recording.sensor_path + " names none beside it)");
    }
    const dvs::video::VideoInfo& info = vr.info;
    dvs::core::Recording& sensors = vr.recording;
    for (const std::string& w : sensors.warnings)
      std::cerr << "dvs_run: warning: " << w << "\n";
    if (a.auto_sync) {
      const dvs::core::SyncResult sr =
          dvs::video::estimate_video_time_offset(vr.source, sensors.log);
      for (auto& g : sensors.log.gyro)
        g.t_ns -= sr.offset_ns;
      for (auto& o : sensors.log.ois)
        o.t_ns -= sr.offset_ns;
      std::fprintf(stderr,
                   "dvs_run: time sync: sensor time offset %+.2f ms (median error %.2f px, "
                   "%.2f px before, %zu points)\n",
                   -static_cast<double>(sr.offset_ns) / 1e6, sr.median_px, sr.median_px_initial,
                   sr.points_used);
    }
    // The sensor file and calibration found beside the video are inputs too.
    inputs.push_back({"sensor log", sensors.sensor_path});
    inputs.push_back({"calibration", sensors.calibration_path});
    for (const auto& f : vr.source.files())
      inputs.push_back({"input frames", f.string()});
    dvs::video::check_distinct_files(inputs, outputs);
    auto predictor = make_predictor(a);

    dvs::video::RunOptions ro;
    ro.zoom = a.zoom;
    if (a.fov_deg) {
      const auto k = dvs::video::scale_intrinsics(*sensors.log.intrinsics, info.width, info.height);
      const double full = 2.0 * std::atan(0.5 * info.width / k.fx) * 180.0 / M_PI;
      if (!(*a.fov_deg > 1.0 && *a.fov_deg <= full))
        throw std::invalid_argument("--fov-deg must be in (1, " + std::to_string(full) + "]");
      ro.zoom = std::tan(0.5 * full * M_PI / 180.0) / std::tan(0.5 * *a.fov_deg * M_PI / 180.0);
    }
    ro.mesh_rows = a.mesh_rows;
    ro.mesh_cols = a.mesh_cols;
    ro.pipeline = a.fixed ? dvs::core::online::RotationPipeline::kFixed
                          : dvs::core::online::RotationPipeline::kFloat;
    ro.limit_to_crop = a.crop_limit;
    if (!a.lens.empty()) {
      ro.lens = dvs::video::lens_option(a.lens, info.width, info.height);
      ro.lens_output = dvs::video::lens_output_option(a.lens_output);
    }
    if (a.horizon_lock) {
      ro.horizon = dvs::video::horizon_lock_option(*a.horizon_lock);
      ro.accel = dvs::video::accel_samples(sensors);
      if (ro.accel.empty())
        throw std::runtime_error("--horizon-lock: " + sensors.sensor_path +
                                 " has no accelerometer data (a .gcsv with ax,ay,az columns)");
    }
    ro.encode = encode;
    ro.flow_preset = dvs::video::parse_flow_preset(a.flow_preset);
    ro.flow_width = a.flow_width;
    ro.threaded = a.threads != 1;
    ro.path_csv = a.path_csv;
    ro.side_by_side = a.side_by_side;
    ro.plot_png = a.plot;
    check_coverage(sensors.log, predictor->lookahead_ns(), info.frame_count, a.allow_partial, ro);
    if (a.max_frames >= 0) {
      ro.frame_count = ro.frame_count < 0 ? a.max_frames : std::min(ro.frame_count, a.max_frames);
    }
    if (!a.quiet) {
      ro.progress = [](long done, long total, double s) {
        const double fps = done / std::max(s, 1e-9);
        std::fprintf(stderr, "\rdvs_run: %ld/%ld frames, %.1f fps, ETA %.0f s   ", done, total, fps,
                     fps > 0 ? (total - done) / fps : 0.0);
      };
    }
    const auto& k = *sensors.log.intrinsics;
    std::cerr << "dvs_run: " << vr.source.describe() << " (" << info.width << "x" << info.height
              << "), " << dvs::core::format_name(sensors.format) << " sensors from "
              << sensors.sensor_path << " (axes: " << sensors.axis_source << ")";
    if (!sensors.calibration_path.empty())
      std::cerr << ", calibration " << sensors.calibration_path;
    std::fprintf(stderr, ", focal %.1f px (%s), readout %.2f ms",
                 ro.lens ? ro.lens->intrinsics().fx : k.fx,
                 ro.lens ? "--lens" : sensors.intrinsics_source.c_str(),
                 static_cast<double>(sensors.log.frames.front().readout_ns) / 1e6);
    if (ro.lens)
      std::cerr << ", lens " << ro.lens->describe() << " (" << a.lens << ", output "
                << dvs::core::to_string(ro.lens_output) << ")";
    if (!sensors.lens_profile.empty())
      std::cerr << ", lens profile " << sensors.lens_profile
                << (ro.lens ? " (named by the log; --lens applies)"
                            : " (not applied: pinhole model; give --lens FILE)");
    if (ro.horizon)
      std::fprintf(stderr, ", horizon lock at %.2f deg (%zu accelerometer samples)",
                   ro.horizon->roll_rad * 180.0 / M_PI, ro.accel.size());
    std::cerr << "\n  predictor " << predictor->name()
              << (predictor->uses_flow() ? " with flow" : " sensor-only");
    if (const auto* learned =
            dynamic_cast<const dvs::core::online::LearnedPredictor*>(predictor.get()))
      std::cerr << ", soft threshold " << learned->model().options().output.soft_threshold;
    std::cerr << (a.fixed ? ", fixed point" : "") << "\n";
    const auto r =
        dvs::video::run_stabilizer(vr.source, sensors.log, a.output, std::move(predictor), ro);
    if (!a.quiet)
      std::fputs("\n", stderr);
    std::fprintf(stderr,
                 "dvs_run: %ld frames in %.2f s (%.1f fps) -> %s [%s %s, %d streams copied]\n",
                 r.frames, r.seconds, r.frames / std::max(r.seconds, 1e-9), a.output.c_str(),
                 r.fourcc.c_str(), r.pix_fmt.c_str(), r.copied_streams);
    for (const std::string& note : r.notes)
      std::fprintf(stderr, "dvs_run: note: %s\n", note.c_str());
    if (r.frames_without_full_lookahead > 0 || r.missing_lookups > 0 || r.mesh_unconverged > 0) {
      std::fprintf(stderr,
                   "dvs_run: note: %ld frames without full look-ahead, %ld clamped lookups, %ld "
                   "unconverged mesh vertices\n",
                   r.frames_without_full_lookahead, r.missing_lookups, r.mesh_unconverged);
    }
    if (ro.horizon) {
      std::fprintf(stderr, "dvs_run: horizon lock on %ld frames, lowest strength %.2f%s\n",
                   r.horizon_frames, r.horizon_min_strength,
                   r.horizon_min_strength < 1.0 ? " (yielded to the crop margin)" : "");
    }
    if (a.profile) {
      const double n = std::max<double>(1.0, static_cast<double>(r.frames));
      const auto& s = r.stages;
      std::fprintf(
          stderr,
          "dvs_run: profile (ms per frame; decode, render and encode on their own threads)\n"
          "  decode %.2f  flow %.2f  model %.2f  mesh %.2f  render %.2f  encode %.2f  "
          "| wall %.2f\n",
          1e3 * s.decode / n, 1e3 * s.flow / n, 1e3 * s.model / n, 1e3 * s.mesh / n,
          1e3 * s.render / n, 1e3 * s.encode / n, 1e3 * r.seconds / n);
    }
  } catch (const dvs::video::OutputRefused& e) {
    std::cerr << "dvs_run: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\ndvs_run: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
