#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dvs/core/sensors/gpmf.hpp"
#include "dvs/core/sensors/sensor_log.hpp"

namespace dvs::core {

// A GoPro file's telemetry over its whole length, and what dvs makes of it: per-sample times, the
// IMU-to-camera axis map, the readout, the in-camera stabilization. Container-free: the payloads
// and their MP4 times come from the video library (dvs/video/gpmf_demux.hpp).

// One packet of the gpmd track: its bytes and its span on the MP4 timeline, in ns from the
// video's first frame.
struct GpmfPacket {
  std::vector<std::uint8_t> bytes;
  TimeNs start_ns = 0;
  TimeNs duration_ns = 0;
};

// One key's samples (GYRO, ACCL, ...) over all payloads, from the camera's device.
struct GpmfSeries {
  std::string key, name, units, orin, orio;
  std::optional<Eigen::Matrix3d> mtrx;
  int elements = 0;
  std::vector<double> values;              // samples x elements, in SIUN units, stored order
  std::vector<std::size_t> payload_first;  // first sample of each payload; size payloads + 1
  std::vector<std::optional<std::uint64_t>> stmp_us;  // per payload
  std::size_t count() const { return elements > 0 ? values.size() / elements : 0; }
};

struct GpmfTelemetry {
  std::string source;  // the file, for messages
  std::string device;  // DVNM of the device that has the GYRO stream
  std::vector<TimeNs> payload_start_ns, payload_duration_ns;
  std::map<std::string, GpmfSeries> series;     // by key
  std::map<std::string, std::string> settings;  // the udta GPMF box's global settings
  const GpmfSeries* find(const std::string& key) const;
};

// Parses every packet (GpmfFormatError on a malformed one) and the udta GPMF box (empty when
// the file has none). A stream missing from some payloads is an error for GYRO (a hole in the
// gyro would be invisible otherwise) and allowed for the others.
GpmfTelemetry read_gpmf_telemetry(const std::vector<GpmfPacket>& packets,
                                  const std::vector<std::uint8_t>& udta_gpmf,
                                  const std::string& source, const GpmfLimits& limits = {});

// The sample clock of a series, fitted per file: payload k starts with sample payload_first[k]
// at t0 + payload_first[k] * period (least squares over every payload boundary, including the
// end of the last; a boundary more than 25 ms off is dropped, worst first, keeping 3). Boundary
// times are the MP4 times, or, where every payload has STMP, the STMP times moved onto the MP4
// timeline by their mean difference from it.
struct GpmfClock {
  double t0_ns = 0.0;
  double period_ns = 0.0;
  double rms_residual_ns = 0.0;  // of the boundaries about the fit
  double max_residual_ns = 0.0;
  std::size_t boundaries_used = 0;  // after dropping outliers (> 25 ms off the fit)
  std::size_t boundaries_total = 0;
  bool from_stmp = false;
  double rate_hz() const { return period_ns > 0.0 ? 1e9 / period_ns : 0.0; }
  // Sample i covers [t0 + i p, t0 + (i + 1) p]; dvs stamps a rate at the end of the interval it
  // applies over (gyro_integration.hpp: omega_i acts over (t_{i-1}, t_i]).
  TimeNs sample_time_ns(std::size_t i) const;
};
GpmfClock fit_gpmf_clock(const GpmfTelemetry& t, const GpmfSeries& s);

// The gyro's columns in dvs's camera frame (camera = M * stored columns), per camera model:
// MTRX (or ORIN -> ORIO) where the stream has it; otherwise the documented table
// (FORMATS.md (h)): HERO5's "Gyroscope (z,x,y)" stores ORIO's ZXY order already. GoPro's ORIO
// frame ZXY is Gyroflow's axis frame (telemetry-parser reads MTRX rows as its orientation
// letters), so M = G * MTRX with G Gyroflow's frame in ours. Throws std::runtime_error naming the
// file for a camera it cannot place (give --orientation, or let dvs_sync find it).
struct GpmfAxisMap {
  Eigen::Matrix3d camera_from_file = Eigen::Matrix3d::Identity();
  std::string source;  // "MTRX", "ORIN YxZ -> ORIO ZXY", "table: HERO5 Gyroscope (z,x,y)"
};
GpmfAxisMap gpmf_axis_map(const GpmfTelemetry& t);

// Whether the camera stabilized the picture itself, from what the file holds.
struct GpmfStabilization {
  bool in_camera = false;
  bool undoable = false;  // per-frame IORI is present: the correction the camera applied
  double max_iori_deg = 0.0;
  std::string evidence;  // "udta EISE=Y (EISA 'HS EIS')", "IORI up to 19.3 deg", "not recorded"
};
GpmfStabilization gpmf_stabilization(const GpmfTelemetry& t);

// The camera model, as well as the file says it (udta MINF; a HERO5's "HDn." firmware tag, once
// the video library added it as settings["firmware"]; else the camera device's DVNM).
std::string gpmf_camera_model(const GpmfTelemetry& t);

}  // namespace dvs::core
