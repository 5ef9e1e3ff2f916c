#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dvs::core {

// GoPro's GPMF telemetry (the `gpmd` track of a GoPro MP4, and the `GPMF` box in its `udta`):
// KLV records, each an 8-byte header (FourCC key, type char, structure size, big-endian 16-bit
// repeat) and structure size x repeat bytes of big-endian data padded to 32 bits; type 0 nests
// more records (`DEVC` devices holding `STRM` streams). Format facts: github.com/gopro/gpmf-parser
// README. This is a pure bytes -> records parser (no container, no libav): the video library
// demuxes the payloads (dvs/video/gpmf_demux.hpp). Layout and rules: src/sensors/FORMATS.md (h).

// A malformed payload: names the file, the payload (0-based packet of the gpmd track), the byte
// offset of the record inside it and the record's FourCC ("" when the header itself is cut).
class GpmfFormatError : public std::runtime_error {
 public:
  GpmfFormatError(std::string file, std::size_t payload, std::size_t offset, std::string fourcc,
                  const std::string& problem);
  const std::string& file() const { return file_; }
  std::size_t payload() const { return payload_; }
  std::size_t offset() const { return offset_; }
  const std::string& fourcc() const { return fourcc_; }

 private:
  std::string file_;
  std::size_t payload_;
  std::size_t offset_;
  std::string fourcc_;
};

struct GpmfWhere {
  std::string file;
  std::size_t payload = 0;
};

struct GpmfLimits {
  std::size_t max_payload_bytes = 16u << 20;  // a real payload is 1 s of telemetry, ~10 kB
  int max_nesting = 8;                        // DEVC > STRM > (a few nested records)
};

// One STRM's samples of one of the keys dvs reads (GYRO, ACCL, CORI, IORI, GRAV, SHUT, SROT),
// with the stream's properties that preceded it. Values are divided by SCAL (one divisor for all
// elements or one per element), so they are in SIUN units (GYRO rad/s, ACCL m/s^2, quaternions
// unit length, SHUT s, SROT ms), in the order the file stores them.
struct GpmfStream {
  std::string device;  // DVNM of the enclosing DEVC ("Camera" on HERO5, "GoPro Max", ...)
  std::string key;     // the data record's FourCC
  std::string name;    // STNM ("Gyroscope (z,x,y)")
  std::string units;   // SIUN
  std::string orin;    // ORIN: the stored columns in GoPro's camera axes ("YxZ"), when given
  std::string orio;    // ORIO: the axes MTRX maps them to ("ZXY")
  std::optional<Eigen::Matrix3d> mtrx;   // MTRX, row-major: orio = MTRX * stored columns
  std::optional<std::uint64_t> stmp_us;  // STMP: the first sample's time, microseconds
  std::optional<std::uint32_t> tsmp;     // TSMP: samples of this stream delivered so far
  int elements = 0;                      // values per sample
  std::vector<double> values;            // count() x elements
  std::size_t offset = 0;                // byte offset of the data record in its payload
  std::size_t count() const { return elements > 0 ? values.size() / elements : 0; }
};

struct GpmfPayload {
  std::vector<GpmfStream> streams;
  // Text and single numbers stored directly in a DEVC, outside any STRM (the udta box's global
  // settings: MINF model, EISE / EISA stabilization, VFOV lens mode, SROT readout, ...).
  std::map<std::string, std::string> settings;
};

// Parses one payload; every header, size, repeat, type and nesting level is checked. Throws
// GpmfFormatError.
GpmfPayload parse_gpmf_payload(const std::uint8_t* data, std::size_t size, const GpmfWhere& where,
                               const GpmfLimits& limits = {});

}  // namespace dvs::core
