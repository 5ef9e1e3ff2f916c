#include "dvs/core/recording/recording.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "dvs/core/sensors/gcsv.hpp"
#include "dvs/core/sensors/paper_dataset.hpp"
#include "dvs/core/sensors/phone_capture.hpp"
#include "dvs/core/sensors/plain_csv.hpp"
#include "dvs/core/sensors/plausibility.hpp"
#include "dvs/engine/io/bounded_read.hpp"

namespace dvs::core {
namespace {

namespace fs = std::filesystem;

// The first line of at most the sniffing prefix (a file of zeros has no end of line to look for).
std::string first_line(const fs::path& p) {
  std::string line = engine::io::read_prefix(p);
  line.resize(std::min(line.size(), line.find('\n')));
  if (line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF) {
    line.erase(0, 3);  // UTF-8 byte order mark
  }
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) {
    line.pop_back();
  }
  return line;
}

bool has_entry_matching(const fs::path& dir, const std::string& part, const std::string& ext) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.find(part) != std::string::npos &&
        (ext.empty() || e.path().extension() == ext)) {
      return true;
    }
  }
  return false;
}

bool is_paper_folder(const fs::path& dir) {
  return has_entry_matching(dir, "frame", ".txt") && has_entry_matching(dir, "gyro", "");
}

bool is_phone_folder(const fs::path& dir) {
  return fs::is_regular_file(dir / "gyro.txt") && fs::is_regular_file(dir / "framestamp.txt");
}

// The format of a sensor file or folder from its content; kAuto when it is none of them.
RecordingFormat sniff(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    // The phone layout's exact names first: framestamp.txt also matches the paper's *frame*.txt.
    if (is_phone_folder(p)) {
      return RecordingFormat::kPhoneCapture;
    }
    if (is_paper_folder(p)) {
      return RecordingFormat::kPaperDataset;
    }
    return RecordingFormat::kAuto;
  }
  const std::string line = first_line(p);
  if (line.rfind("dvs-sensors", 0) == 0) {
    return RecordingFormat::kPlainCsv;
  }
  if (line == "GYROFLOW IMU LOG" || line == "CAMERA IMU LOG") {
    return RecordingFormat::kGcsv;
  }
  return RecordingFormat::kAuto;
}

// The sensor log beside a video, in the documented order; empty when there is none.
std::string find_log_beside(const fs::path& video) {
  const fs::path dir = video.parent_path().empty() ? fs::path(".") : video.parent_path();
  const std::string stem = video.stem().string();
  for (const fs::path& c : {dir / (stem + ".sensors.csv"), dir / (stem + ".csv")}) {
    if (fs::is_regular_file(c) && sniff(c) == RecordingFormat::kPlainCsv) {
      return c.string();
    }
  }
  if (fs::is_regular_file(dir / (stem + ".gcsv"))) {
    return (dir / (stem + ".gcsv")).string();
  }
  if (is_phone_folder(dir) || is_paper_folder(dir)) {
    return dir.string();
  }
  return {};
}

// A video with no log beside it and none inside: what was looked for, and the ways to get one.
std::string no_log_message(const fs::path& video, const EmbeddedLogReaders& readers) {
  const std::string stem = video.stem().string();
  std::string inside;
  for (const auto& r : readers) {
    inside += (inside.empty() ? "" : ", ") + r->name();
  }
  return video.string() + ": no gyro data found. Looked beside the video for " + stem +
         ".sensors.csv, " + stem + ".csv, " + stem +
         ".gcsv, a paper-layout folder with *frame*.txt and *gyro*, a phone capture with gyro.txt "
         "and framestamp.txt; and inside it for " +
         (inside.empty() ? std::string("nothing (no embedded-log readers were given)") : inside) +
         ". Ways to get a log: a GoPro (HERO5 and later) records its gyro in the MP4 itself "
         "(use the camera's original file, not an edited export); for other cameras (Sony, DJI, "
         "Insta360, ...) Gyroflow (gyroflow.xyz) reads the telemetry and exports it as a .gcsv, "
         "and phone gyro-logging apps write .gcsv; put it beside the video as " +
         stem +
         ".gcsv (or give --sensors FILE), then `dvs_sync VIDEO -w` fits its time offset, readout "
         "and axes (docs/user-guide.md)";
}
// Trailing number of a file name's stem ("RE_frame-99.jpg" -> 99); nullopt when it has none.
std::optional<long> trailing_number(const fs::path& p) {
  const std::string s = p.stem().string();
  std::size_t i = s.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) {
    --i;
  }
  if (i == s.size() || s.size() - i > 9) {
    return std::nullopt;
  }
  return std::stol(s.substr(i));
}

bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".jpg" || e == ".jpeg" || e == ".png" || e == ".bmp" || e == ".tif" || e == ".tiff";
}

void add_warnings(Recording& r, const SensorWarnings& w) {
  for (const auto& s : w) {
    r.warnings.push_back(s.to_string());
  }
}

// One frame per video timestamp; direction 1 is bottom to top (FrameTiming's signed readout:
// row 0 is read last).
std::vector<FrameTiming> frames_from_video(const RecordingHints& h, TimeNs rs, int direction) {
  std::vector<FrameTiming> frames;
  frames.reserve(h.video_frame_times_ns.size());
  for (const TimeNs t : h.video_frame_times_ns) {
    FrameTiming f;
    f.t_start_ns = t;
    f.readout_ns = rs;
    if (direction == 1) {
      f.t_start_ns += rs;
      f.readout_ns = -rs;
    }
    frames.push_back(f);
  }
  return frames;
}

void read_gcsv_into(Recording& r, const RecordingHints& h,
                    const std::optional<Eigen::Matrix3d>& map, const std::optional<TimeNs>& readout,
                    const std::optional<int>& direction) {
  GcsvOptions o;
  o.axis_map = map;
  o.limits = h.limits;
  SensorWarnings w;
  GcsvLog g = read_gcsv(r.sensor_path, o, &w);
  add_warnings(r, w);
  r.log = std::move(g.log);
  r.accel = std::move(g.accel);
  r.metadata = g.meta.other;
  r.metadata["id"] = g.meta.id;
  r.metadata["orientation"] = g.meta.orientation;
  for (const char* key : {"lensprofile", "lens_profile", "lens_info"}) {
    if (auto it = g.meta.other.find(key); it != g.meta.other.end() && !it->second.empty()) {
      r.lens_profile = it->second;
      break;
    }
  }
  if (!map) {
    r.axis_source = "file orientation " + g.meta.orientation;
    if (!g.meta.orientation_given) {
      r.warnings.push_back(r.sensor_path + ": no orientation line; Gyroflow's default " +
                           g.meta.orientation + " assumed");
    }
  }
  if (h.video_frame_times_ns.empty()) {
    throw std::runtime_error(r.sensor_path +
                             ": a .gcsv has no frame times; they come from the video's timestamps, "
                             "and no video was given or found beside it");
  }
  const TimeNs rs =
      readout.value_or(std::llround(g.meta.frame_readout_time_ms.value_or(0.0) * 1e6));
  if (!readout && !g.meta.frame_readout_time_ms) {
    r.warnings.push_back(r.sensor_path +
                         ": no frame_readout_time; rolling shutter ignored (give --readout-ms or "
                         "estimate it with dvs_sync)");
  }
  r.log.frames = frames_from_video(h, rs, direction.value_or(g.meta.frame_readout_direction));
}

// A log stored inside the video (EmbeddedLog): gyro and accelerometer through the axis map, the
// frames from the video's timestamps.
void read_embedded_into(Recording& r, const RecordingHints& h, EmbeddedLog e,
                        const std::optional<Eigen::Matrix3d>& map,
                        const std::optional<TimeNs>& readout, const std::optional<int>& direction) {
  r.metadata = std::move(e.metadata);
  r.metadata["format"] = e.format;
  r.lens_hint = e.lens_hint;
  if (e.lens_hint.find("fisheye") != std::string::npos) {
    r.warnings.push_back(
        r.sensor_path + ": " + e.lens_hint +
        "; dvs assumes a pinhole unless --lens PROFILE is given: use Gyroflow's lens profile "
        "(CC0) for this camera model, mode and aspect ratio (e.g. " +
        r.metadata["camera"] + ", Wide, 16:9), see docs/user-guide.md");
  }
  r.in_camera_stabilized = e.in_camera_stabilized;
  r.in_camera_evidence = e.in_camera_evidence;
  for (auto& w : e.warnings) {
    r.warnings.push_back(std::move(w));
  }
  if (e.in_camera_stabilized) {
    if (h.in_camera_stabilization == InCameraStabilization::kRefuse) {
      throw std::runtime_error(
          r.sensor_path + ": the camera stabilized this video itself (" + e.in_camera_evidence +
          "); its raw gyro would stabilize it a second time and over-correct. " + e.how_to_avoid +
          ", or give a log of the stabilized picture's motion");
    }
    r.warnings.push_back(r.sensor_path + ": stabilized in the camera (" + e.in_camera_evidence +
                         "); read anyway, its raw gyro over-corrects the picture");
  }
  const Eigen::Matrix3d m = map.value_or(e.camera_from_file);
  if (!map) {
    r.axis_source = e.axis_source;
  }
  r.log = std::move(e.log);
  for (auto& g : r.log.gyro) {
    g.omega = m * g.omega;
  }
  r.accel = std::move(e.accel);
  for (auto& a : r.accel) {
    a = m * a;
  }
  if (h.video_frame_times_ns.empty()) {
    throw std::runtime_error(r.sensor_path + ": the video's frame times were not given");
  }
  const std::optional<TimeNs> rs = readout ? readout : e.readout_ns;
  if (!rs) {
    r.warnings.push_back(r.sensor_path + ": the " + r.metadata["format"] +
                         " telemetry has no readout time; rolling shutter ignored (give "
                         "--readout-ms or estimate it with dvs_sync)");
  }
  r.log.frames = frames_from_video(h, rs.value_or(0), direction.value_or(0));
  if (e.exposure_ns.size() == r.log.frames.size()) {
    for (std::size_t i = 0; i < r.log.frames.size(); ++i) {
      r.log.frames[i].exposure_ns = e.exposure_ns[i];
    }
  }
}

void read_phone_into(Recording& r, const RecordingHints& h,
                     const std::optional<Eigen::Matrix3d>& map,
                     const std::optional<long>& frame_offset) {
  PhoneCaptureOptions o;
  o.limits = h.limits;
  if (map) {
    o.axis_map = *map;
  } else {
    r.warnings.push_back(r.sensor_path +
                         ": a phone capture does not say how its gyro axes sit in the camera; "
                         "identity assumed (give --calibration FILE, which dvs_sync writes, or "
                         "--orientation)");
    r.axis_source = "identity (assumed)";
  }
  SensorWarnings w;
  SensorLog all = read_phone_capture(r.sensor_path, o, &w);
  add_warnings(r, w);
  // Frames: the numbered images in frames/ (file N is row N + frame_index_offset), else all rows.
  const fs::path frames_dir = fs::path(r.sensor_path) / "frames";
  std::vector<std::pair<long, fs::path>> images;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec)) {
    if (e.is_regular_file() && is_image(e.path())) {
      if (const auto n = trailing_number(e.path())) {
        images.emplace_back(*n, e.path());
      }
    }
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) {
    r.log = std::move(all);
    return;
  }
  const long offset = frame_offset.value_or(0);
  if (!frame_offset) {
    r.warnings.push_back(r.sensor_path +
                         ": which framestamp row is which image is not known; file N taken as "
                         "0-based row N (a calibration's frame_index_offset says otherwise)");
  }
  r.log.gyro = std::move(all.gyro);
  r.log.ois = std::move(all.ois);
  r.log.intrinsics = all.intrinsics;
  r.log.source = all.source;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const long row = images[i].first + offset;
    if (row < 0 || row >= static_cast<long>(all.frames.size())) {
      throw std::runtime_error(
          images[i].second.string() + ": image " + std::to_string(images[i].first) +
          " is framestamp row " + std::to_string(row) + " (0-based), outside the " +
          std::to_string(all.frames.size()) + " rows of " + r.sensor_path + "/framestamp.txt");
    }
    if (i > 0 && images[i].first != images[i - 1].first + 1) {
      throw std::runtime_error(frames_dir.string() + ": image numbers jump from " +
                               std::to_string(images[i - 1].first) + " to " +
                               std::to_string(images[i].first) + "; frames must be consecutive");
    }
    r.log.frames.push_back(all.frames[static_cast<std::size_t>(row)]);
    r.frame_images.push_back(images[i].second.string());
    r.frame_numbers.push_back(images[i].first);
  }
  r.frame_table = std::move(all.frames);
}

// Every number against the video, before any work (dvs/core/sensors/plausibility.hpp): the
// intrinsics the recording will use, the readout against the frame period, the rates against a
// camera gyro's range. Each message names where the value came from.
void check_plausible(Recording& r, const RecordingHints& h, const Calibration& cal,
                     const std::string& sensors) {
  const Intrinsics& k = *r.log.intrinsics;
  const std::string intrinsics_from =
      r.intrinsics_source == "calibration"
          ? r.calibration_path + ": intrinsics (scaled to the video)"
      : r.intrinsics_source == "log" ? sensors + ": the log's intrinsics (scaled to the video)"
                                     : "the intrinsics (" + r.intrinsics_source + ")";
  check_intrinsics(k, k.width, k.height, intrinsics_from);
  if (const auto period = median_frame_period(r.log.frames)) {
    TimeNs longest = 0;
    for (const FrameTiming& f : r.log.frames) {
      longest = std::max(longest, f.readout_ns < 0 ? -f.readout_ns : f.readout_ns);
    }
    const std::string readout_from = h.readout_ns     ? std::string("--readout-ms")
                                     : cal.readout_ns ? r.calibration_path + ": readout_ns"
                                     : r.format == RecordingFormat::kGcsv
                                         ? sensors + ": frame_readout_time"
                                         : sensors + ": the log's frame readout";
    check_readout(longest, *period, readout_from);
  }
  if (auto warning = check_gyro_rates(r.log.gyro, sensors)) {
    r.warnings.push_back(std::move(*warning));
  }
}

}  // namespace

const char* format_name(RecordingFormat f) {
  switch (f) {
    case RecordingFormat::kPlainCsv:
      return "dvs-sensors csv";
    case RecordingFormat::kGcsv:
      return "gcsv";
    case RecordingFormat::kPaperDataset:
      return "paper";
    case RecordingFormat::kPhoneCapture:
      return "phone";
    case RecordingFormat::kEmbedded:
      return "embedded";
    case RecordingFormat::kAuto:
      break;
  }
  return "auto";
}

RecordingFormat detect_format(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec) ? sniff(path) : RecordingFormat::kAuto;
}

std::string video_beside(const std::string& sensor_file) {
  const fs::path p(sensor_file);
  for (const char* ext : {".mp4", ".MP4", ".mov", ".MOV", ".mkv", ".MKV", ".avi", ".AVI"}) {
    fs::path v = p;
    v.replace_extension(ext);
    if (fs::is_regular_file(v)) {
      return v.string();
    }
  }
  return {};
}

std::vector<std::string> calibration_candidates(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    return {(p / "dvs.calib.txt").string()};
  }
  fs::path c = p;
  c.replace_extension(".calib.txt");
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  return {c.string(), (dir / "dvs.calib.txt").string()};
}

namespace {

// A path open_recording can read: it exists, and is a file or a folder.
void check_readable(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw std::runtime_error(path + ": no such file or folder");
  }
  if (!fs::is_directory(path, ec) && !fs::is_regular_file(path, ec)) {
    // A device or FIFO (/dev/zero) would be read without end by whatever tried it first.
    throw std::runtime_error(path +
                             ": not a regular file or a folder (a device, FIFO or socket); "
                             "expected a video, a sensor log or a recording folder");
  }
}

// Where the sensor log is: the one the hints name, the path itself, a log beside the video, or
// one inside the video (read into `embedded`). Sets the video path where `path` is a video.
std::string locate_sensors(Recording& r, const std::string& path, const RecordingHints& h,
                           std::optional<EmbeddedLog>& embedded) {
  std::error_code ec;
  const RecordingFormat path_format = sniff(path);
  std::string sensors = h.sensors;
  if (sensors.empty()) {
    if (path_format != RecordingFormat::kAuto) {
      sensors = path;
    } else if (fs::is_directory(path, ec)) {
      throw std::runtime_error(path +
                               ": not a recording folder (expected a paper-layout folder with "
                               "*frame*.txt and *gyro*, or a phone capture with gyro.txt and "
                               "framestamp.txt)");
    } else {
      r.video_path = path;
      sensors = find_log_beside(path);
      for (std::size_t i = 0; sensors.empty() && i < h.embedded_readers.size(); ++i) {
        embedded = h.embedded_readers[i]->read(path);
        if (embedded) {
          sensors = path;
        }
      }
      if (sensors.empty()) {
        throw std::runtime_error(no_log_message(path, h.embedded_readers));
      }
    }
  } else if (path_format == RecordingFormat::kAuto && !fs::is_directory(path, ec)) {
    r.video_path = path;
  }
  if (!fs::exists(sensors, ec)) {
    throw std::runtime_error(sensors + ": no such file or folder");
  }
  return sensors;
}

// The log's format: embedded when a reader found one, else the hint's, else sniffed.
RecordingFormat choose_format(const std::string& sensors, const RecordingHints& h, bool embedded) {
  const RecordingFormat format = embedded                             ? RecordingFormat::kEmbedded
                                 : h.format != RecordingFormat::kAuto ? h.format
                                                                      : sniff(sensors);
  if (format == RecordingFormat::kEmbedded && !embedded) {
    throw std::runtime_error(sensors +
                             ": an embedded log is read from the video it is in, not "
                             "named as a format");
  }
  if (format == RecordingFormat::kAuto) {
    throw std::runtime_error(
        sensors +
        ": not a sensor log dvs knows (a .gcsv starts with 'GYROFLOW IMU LOG', "
        "a dvs plain log with 'dvs-sensors,1'; folders hold the paper layout "
        "or a phone capture)");
  }
  return format;
}

// The calibration: named, or the first candidate beside the video or the log.
void read_calibration_into(Recording& r, const RecordingHints& h, const std::string& sensors) {
  std::error_code ec;
  if (!h.calibration.empty()) {
    r.calibration_path = h.calibration;
  } else if (h.find_calibration) {
    std::vector<std::string> candidates;
    for (const std::string& base : {r.video_path, sensors}) {
      if (!base.empty()) {
        for (auto& c : calibration_candidates(base)) {
          candidates.push_back(std::move(c));
        }
      }
    }
    for (const auto& c : candidates) {
      if (fs::is_regular_file(c, ec)) {
        r.calibration_path = c;
        break;
      }
    }
  }
  if (!r.calibration_path.empty()) {
    r.calibration = read_calibration(r.calibration_path);
  }
}

// The gyro's axes in the camera: the option's, the calibration's, or none (the format's own).
std::optional<Eigen::Matrix3d> choose_axis_map(Recording& r, const RecordingHints& h,
                                               const Calibration& cal) {
  std::optional<Eigen::Matrix3d> map = h.axis_map;
  r.axis_source = "option";
  if (!map && cal.axis_map) {
    map = cal.axis_map;
    r.axis_source = "calibration";
  }
  if (!map) {
    r.axis_source = "format";
  }
  return map;
}

void read_plain_csv_into(Recording& r, const RecordingHints& h,
                         const std::optional<Eigen::Matrix3d>& map) {
  SensorWarnings w;
  r.log = read_plain_csv(r.sensor_path, h.limits, &w);
  add_warnings(r, w);
  if (map) {
    for (auto& g : r.log.gyro) {
      g.omega = *map * g.omega;
    }
  }
}

void read_paper_into(Recording& r, const RecordingHints& h,
                     const std::optional<Eigen::Matrix3d>& map) {
  PaperDatasetOptions o;
  if (map) {
    o.axis_map = *map;
  }
  o.limits = h.limits;
  SensorWarnings w;
  PaperDataset d = read_paper_dataset(r.sensor_path, o, &w);
  add_warnings(r, w);
  r.files_read = std::move(d.files_read);
  r.log = std::move(d.log);
  r.flow_forward = std::move(d.flow_forward);
  r.flow_backward = std::move(d.flow_backward);
  if (r.video_path.empty()) {
    r.video_path = d.video_path;
  }
}

// The log, by its format, through the axis map.
void read_log_into(Recording& r, const RecordingHints& h, const Calibration& cal,
                   const std::optional<Eigen::Matrix3d>& map, const std::optional<TimeNs>& readout,
                   std::optional<EmbeddedLog>& embedded) {
  switch (r.format) {
    case RecordingFormat::kPlainCsv:
      read_plain_csv_into(r, h, map);
      break;
    case RecordingFormat::kGcsv:
      if (r.video_path.empty()) {
        r.video_path = video_beside(r.sensor_path);
      }
      read_gcsv_into(r, h, map, readout, cal.readout_direction);
      break;
    case RecordingFormat::kPaperDataset:
      read_paper_into(r, h, map);
      break;
    case RecordingFormat::kPhoneCapture:
      read_phone_into(r, h, map, cal.frame_index_offset);
      break;
    case RecordingFormat::kEmbedded:
      read_embedded_into(r, h, std::move(*embedded), map, readout, cal.readout_direction);
      break;
    case RecordingFormat::kAuto:
      break;
  }
}

void list_files_read(Recording& r, const std::string& sensors) {
  std::error_code ec;
  if (r.format == RecordingFormat::kPhoneCapture) {
    r.files_read = {sensors + "/gyro.txt", sensors + "/framestamp.txt"};
  } else if (!fs::is_directory(sensors, ec)) {
    r.files_read = {sensors};
  }
  for (const std::string& f : {r.calibration_path, r.video_path}) {
    if (!f.empty()) {
      r.files_read.push_back(f);
    }
  }
}

// Frames taken from the video (gcsv, embedded) already have the readout and direction.
bool frames_timed_by_video(RecordingFormat f) {
  return f == RecordingFormat::kGcsv || f == RecordingFormat::kEmbedded;
}

// The readout and its direction on the frames the log timed itself.
void apply_readout(Recording& r, const std::optional<TimeNs>& readout, const Calibration& cal) {
  if (frames_timed_by_video(r.format)) {
    return;
  }
  for (auto* frames : {&r.log.frames, &r.frame_table}) {
    for (auto& f : *frames) {
      if (readout) {
        f.readout_ns = *readout;
      }
      if (cal.readout_direction.value_or(0) == 1) {
        f.t_start_ns += f.readout_ns;
        f.readout_ns = -f.readout_ns;
      }
    }
  }
}

// Intrinsics from a focal length or a field of view given as an option, for a w x hh frame.
void set_option_intrinsics(Recording& r, const RecordingHints& h, const std::string& sensors, int w,
                           int hh) {
  if (w <= 0 || hh <= 0) {
    throw std::runtime_error(sensors +
                             ": a focal length or field of view needs the frame size, "
                             "and neither the video nor the log gives it");
  }
  double f = 0.0;
  if (h.focal_px) {
    f = *h.focal_px;
    r.intrinsics_source = "--focal";
    check_focal_length(f, w, "--focal");
  } else {
    check_field_of_view(*h.fov_deg, "--camera-fov-deg");
    f = 0.5 * w / std::tan(0.5 * *h.fov_deg * std::numbers::pi / 180.0);
    r.intrinsics_source = "--fov-deg";
  }
  r.log = std::move(r.log).scaled_to(w, hh);
  r.log.intrinsics = Intrinsics{f, f, w / 2.0, hh / 2.0, w, hh};
}

// Intrinsics, for the video's size when it is known. The log's OIS offsets are pixels of the
// frame its intrinsics describe, so they go to that size with them (SensorLog::scaled_to),
// whichever intrinsics are used.
void set_intrinsics(Recording& r, const RecordingHints& h, const Calibration& cal,
                    const std::string& sensors) {
  int w = h.video_width;
  int hh = h.video_height;
  if (w <= 0 || hh <= 0) {
    const std::optional<Intrinsics>& k = cal.intrinsics ? cal.intrinsics : r.log.intrinsics;
    if (k) {
      w = k->width;
      hh = k->height;
    }
  }
  if (h.focal_px || h.fov_deg) {
    set_option_intrinsics(r, h, sensors, w, hh);
  } else if (cal.intrinsics) {
    check_same_aspect(*cal.intrinsics, w, hh, r.calibration_path + ": intrinsics");
    r.log = std::move(r.log).scaled_to(w, hh);
    r.log.intrinsics = cal.intrinsics->scaled_to(w, hh);
    r.intrinsics_source = "calibration";
  } else if (r.log.intrinsics) {
    check_same_aspect(*r.log.intrinsics, w, hh, sensors + ": the log's intrinsics");
    r.log = std::move(r.log).scaled_to(w, hh);
    r.intrinsics_source = "log";
  } else {
    if (w <= 0 || hh <= 0) {
      throw std::runtime_error(sensors +
                               ": no intrinsics in the log and no frame size to assume "
                               "them from; give the video or --focal");
    }
    const double f = w / h.default_width_over_focal;
    r.log.intrinsics = Intrinsics{f, f, w / 2.0, hh / 2.0, w, hh};
    r.intrinsics_source = "default (width / 1.27)";
    r.warnings.push_back(
        sensors + ": no focal length in the log; assumed width / 1.27 = " + std::to_string(f) +
        " px (give --focal, --camera-fov-deg or a calibration)");
  }
}

// A log with gyro samples and frames, and a warning when its frames and the video's disagree.
void check_complete(Recording& r, const RecordingHints& h, const std::string& sensors) {
  if (r.log.gyro.empty()) {
    throw std::runtime_error(sensors + ": the sensor log has no gyro samples");
  }
  if (r.log.frames.empty()) {
    throw std::runtime_error(sensors + ": the sensor log has no frame timing");
  }
  if (!h.video_frame_times_ns.empty() && !frames_timed_by_video(r.format) &&
      h.video_frame_times_ns.size() != r.log.frames.size()) {
    r.warnings.push_back(sensors + ": " + std::to_string(r.log.frames.size()) +
                         " frames in the log, " + std::to_string(h.video_frame_times_ns.size()) +
                         " in the video");
  }
}

}  // namespace

Recording open_recording(const std::string& path, const RecordingHints& h) {
  Recording r;
  check_readable(path);
  std::optional<EmbeddedLog> embedded;
  const std::string sensors = locate_sensors(r, path, h, embedded);
  r.sensor_path = sensors;
  r.format = choose_format(sensors, h, embedded.has_value());
  read_calibration_into(r, h, sensors);
  const Calibration cal = r.calibration.value_or(Calibration{});
  const std::optional<Eigen::Matrix3d> map = choose_axis_map(r, h, cal);
  const std::optional<TimeNs> readout = h.readout_ns ? h.readout_ns : cal.readout_ns;
  read_log_into(r, h, cal, map, readout, embedded);
  list_files_read(r, sensors);
  apply_readout(r, readout, cal);
  r.log = std::move(r.log).shifted_by(h.time_offset_ns.value_or(cal.time_offset_ns.value_or(0)));
  set_intrinsics(r, h, cal, sensors);
  check_complete(r, h, sensors);
  check_plausible(r, h, cal, sensors);
  r.log.source = sensors;
  return r;
}

}  // namespace dvs::core
