// The GPMF KLV parser: bytes of one payload -> the streams dvs reads. Every record's header is
// checked before its data is touched, so no input can read outside the buffer.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "dvs/core/sensors/gpmf.hpp"

namespace dvs::core {
namespace {

std::string compose(const std::string& file, std::size_t payload, std::size_t offset,
                    const std::string& fourcc, const std::string& problem) {
  std::string msg = (file.empty() ? std::string("<input>") : file) + ": GPMF payload " +
                    std::to_string(payload) + ", byte " + std::to_string(offset);
  if (!fourcc.empty()) {
    msg += ", " + fourcc;
  }
  return msg + ": " + problem;
}

// The size of one value of a GPMF type char; 0 for nested (0), complex ('?') and unknown types.
std::size_t type_size(char t) {
  switch (t) {
    case 'b':
    case 'B':
    case 'c':
      return 1;
    case 's':
    case 'S':
      return 2;
    case 'l':
    case 'L':
    case 'f':
    case 'q':
    case 'F':
      return 4;
    case 'd':
    case 'j':
    case 'J':
    case 'Q':
      return 8;
    case 'G':
    case 'U':
      return 16;
    default:
      return 0;
  }
}

bool is_number_type(char t) {
  return t == 'b' || t == 'B' || t == 's' || t == 'S' || t == 'l' || t == 'L' || t == 'f' ||
         t == 'd' || t == 'j' || t == 'J' || t == 'q' || t == 'Q';
}

std::uint64_t read_be(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    v = (v << 8) | p[i];
  }
  return v;
}

// One big-endian value of number type `t` at p (type_size(t) bytes readable).
double read_number(const std::uint8_t* p, char t) {
  switch (t) {
    case 'b':
      return static_cast<std::int8_t>(p[0]);
    case 'B':
      return p[0];
    case 's':
      return static_cast<std::int16_t>(read_be(p, 2));
    case 'S':
      return static_cast<double>(read_be(p, 2));
    case 'l':
      return static_cast<std::int32_t>(read_be(p, 4));
    case 'L':
      return static_cast<double>(read_be(p, 4));
    case 'q':
      return static_cast<std::int32_t>(read_be(p, 4)) / 65536.0;
    case 'f': {
      const auto u = static_cast<std::uint32_t>(read_be(p, 4));
      float f = 0.0f;
      std::memcpy(&f, &u, 4);
      return f;
    }
    case 'd': {
      const std::uint64_t u = read_be(p, 8);
      double d = 0.0;
      std::memcpy(&d, &u, 8);
      return d;
    }
    case 'j':
      return static_cast<double>(static_cast<std::int64_t>(read_be(p, 8)));
    case 'J':
      return static_cast<double>(read_be(p, 8));
    case 'Q':
      return static_cast<double>(static_cast<std::int64_t>(read_be(p, 8))) / 4294967296.0;
    default:
      return 0.0;
  }
}

// The keys dvs reads and how many values each sample must hold.
int expected_elements(const std::string& key) {
  if (key == "GYRO" || key == "ACCL" || key == "GRAV") {
    return 3;
  }
  if (key == "CORI" || key == "IORI") {
    return 4;
  }
  if (key == "SHUT" || key == "SROT") {
    return 1;
  }
  return 0;
}

struct Record {
  std::string key;
  char type = 0;
  std::size_t struct_size = 0;
  std::size_t repeat = 0;
  std::size_t at = 0;     // header offset
  std::size_t data = 0;   // data offset
  std::size_t bytes = 0;  // struct_size * repeat
  std::size_t next = 0;   // offset of the following record (32-bit aligned)
};

// What a STRM's earlier records say about its data records (GPMF's "property hierarchy": each
// applies to what follows it in the same nest).
struct StreamProps {
  std::string name, units, orin, orio, complex_type;
  std::vector<double> scale;
  std::optional<Eigen::Matrix3d> mtrx;
  std::optional<std::uint64_t> stmp_us;
  std::optional<std::uint32_t> tsmp;
};

class Parser {
 public:
  Parser(const std::uint8_t* d, std::size_t n, const GpmfWhere& w, const GpmfLimits& l)
      : d_(d), n_(n), where_(w), limits_(l) {}

  GpmfPayload run() {
    if (n_ > limits_.max_payload_bytes) {
      fail(0, "",
           "payload of " + std::to_string(n_) + " bytes, more than the limit of " +
               std::to_string(limits_.max_payload_bytes));
    }
    if (n_ % 4 != 0) {
      fail(0, "", "payload of " + std::to_string(n_) + " bytes; GPMF is 32-bit aligned");
    }
    level(0, n_, 0, "", nullptr);
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& key, const std::string& problem) const {
    throw GpmfFormatError(where_.file, where_.payload, at, key, problem);
  }

  Record header(std::size_t at, std::size_t end) const {
    if (end - at < 8) {
      fail(at, "", "a record header needs 8 bytes, " + std::to_string(end - at) + " left");
    }
    Record r;
    r.at = at;
    for (int i = 0; i < 4; ++i) {
      const unsigned char c = d_[at + i];
      if (c < 0x20 || c > 0x7e) {
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%02x", c);
        fail(at, "", std::string("a FourCC key of printable ASCII, found byte ") + hex);
      }
      r.key.push_back(static_cast<char>(c));
    }
    r.type = static_cast<char>(d_[at + 4]);
    r.struct_size = d_[at + 5];
    r.repeat = static_cast<std::size_t>(read_be(d_ + at + 6, 2));
    r.data = at + 8;
    r.bytes = r.struct_size * r.repeat;
    if (r.bytes > end - r.data) {
      fail(at, r.key,
           std::to_string(r.struct_size) + " x " + std::to_string(r.repeat) + " = " +
               std::to_string(r.bytes) + " bytes of data, only " + std::to_string(end - r.data) +
               " left in its container");
    }
    const std::size_t padded = (r.bytes + 3) & ~static_cast<std::size_t>(3);
    r.next = r.data + std::min(padded, end - r.data);
    const std::size_t ts = type_size(r.type);
    if (ts > 0 && r.struct_size % ts != 0) {
      fail(at, r.key,
           "structure size " + std::to_string(r.struct_size) + " is not a multiple of type '" +
               std::string(1, r.type) + "' (" + std::to_string(ts) + " bytes)");
    }
    return r;
  }

  bool all_zero(std::size_t begin, std::size_t end) const {
    for (std::size_t i = begin; i < end; ++i) {
      if (d_[i] != 0) {
        return false;
      }
    }
    return true;
  }

  std::string text(const Record& r) const {
    std::string s(reinterpret_cast<const char*>(d_ + r.data), r.bytes);
    s.resize(std::strlen(s.c_str()));
    while (!s.empty() && s.back() == ' ') {
      s.pop_back();
    }
    return s;
  }

  std::vector<double> numbers(const Record& r) const {
    if (!is_number_type(r.type)) {
      fail(r.at, r.key, std::string("numbers, found type '") + (r.type ? r.type : '0') + "'");
    }
    const std::size_t ts = type_size(r.type);
    std::vector<double> v(r.bytes / ts);
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] = read_number(d_ + r.data + i * ts, r.type);
      if (!std::isfinite(v[i])) {
        fail(r.at, r.key, "value " + std::to_string(i) + " is not finite");
      }
    }
    return v;
  }

  // The byte size of one sample of a TYPE string ("lLlsSSSSSSSBBBb", "f[8]L"); 0 when it names
  // an unknown type.
  std::size_t complex_size(const std::string& t, const Record& r) const {
    std::size_t total = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::size_t ts = type_size(t[i]);
      if (ts == 0) {
        return 0;
      }
      std::size_t count = 1;
      if (i + 1 < t.size() && t[i + 1] == '[') {
        const std::size_t close = t.find(']', i + 2);
        if (close == std::string::npos || close == i + 2 || close - i - 2 > 4) {
          fail(r.at, r.key, "TYPE '" + t + "' has a bad array count");
        }
        count = 0;
        for (std::size_t k = i + 2; k < close; ++k) {
          if (t[k] < '0' || t[k] > '9') {
            fail(r.at, r.key, "TYPE '" + t + "' has a bad array count");
          }
          count = count * 10 + static_cast<std::size_t>(t[k] - '0');
        }
        i = close;
      }
      total += ts * count;
    }
    return total;
  }

  void data_record(const Record& r, const std::string& device, const StreamProps& p) {
    GpmfStream s;
    s.device = device;
    s.key = r.key;
    s.name = p.name;
    s.units = p.units;
    s.orin = p.orin;
    s.orio = p.orio;
    s.mtrx = p.mtrx;
    s.stmp_us = p.stmp_us;
    s.tsmp = p.tsmp;
    s.offset = r.at;
    const int want = expected_elements(r.key);
    std::vector<double> v = numbers(r);
    const std::size_t per_sample = r.struct_size / type_size(r.type);
    if (per_sample != static_cast<std::size_t>(want)) {
      fail(r.at, r.key,
           std::to_string(want) + " values per sample, found " + std::to_string(per_sample) +
               " (structure size " + std::to_string(r.struct_size) + ", type '" + r.type + "')");
    }
    if (!p.scale.empty()) {
      if (p.scale.size() != 1 && p.scale.size() != per_sample) {
        fail(r.at, r.key,
             "SCAL with 1 or " + std::to_string(per_sample) + " divisors, found " +
                 std::to_string(p.scale.size()));
      }
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] /= p.scale.size() == 1 ? p.scale[0] : p.scale[i % per_sample];
      }
    }
    s.elements = want;
    s.values = std::move(v);
    out_.streams.push_back(std::move(s));
  }

  void property(const Record& r, StreamProps& p) {
    const std::string& k = r.key;
    if (k == "STNM") {
      p.name = text(r);
    } else if (k == "SIUN") {
      p.units = text(r);
    } else if (k == "ORIN" || k == "ORIO") {
      const std::string s = text(r);
      if (r.type != 'c' || s.size() != 3) {
        fail(r.at, k, "three letters (type 'c'), found '" + s + "'");
      }
      (k == "ORIN" ? p.orin : p.orio) = s;
    } else if (k == "TYPE") {
      if (r.type != 'c') {
        fail(r.at, k, "a type string (type 'c')");
      }
      p.complex_type = text(r);
    } else if (k == "SCAL") {
      p.scale = numbers(r);
      for (const double s : p.scale) {
        if (s == 0.0) {
          fail(r.at, k, "non-zero divisors, found 0");
        }
      }
    } else if (k == "MTRX") {
      const std::vector<double> m = numbers(r);
      if (m.size() != 9) {
        fail(r.at, k, "9 values (a 3x3 matrix), found " + std::to_string(m.size()));
      }
      Eigen::Matrix3d mat = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 9; ++i) {
        mat(i / 3, i % 3) = m[static_cast<std::size_t>(i)];
      }
      p.mtrx = mat;
    } else if (k == "STMP" || k == "TSMP") {
      if (r.type != (k == "STMP" ? 'J' : 'L') || r.repeat != 1 ||
          r.struct_size != (k == "STMP" ? 8u : 4u)) {
        fail(r.at, k,
             std::string("one value of type '") + (k == "STMP" ? "J" : "L") + "', found type '" +
                 (r.type ? r.type : '0') + "' " + std::to_string(r.struct_size) + " x " +
                 std::to_string(r.repeat));
      }
      const std::uint64_t v = read_be(d_ + r.data, r.struct_size);
      if (k == "STMP") {
        p.stmp_us = v;
      } else {
        p.tsmp = static_cast<std::uint32_t>(v);
      }
    }
  }

  // Text and single numbers, first occurrence kept (the udta box's settings; HERO7 nests them
  // in a STRM, the MAX directly in its DEVC).
  void setting(const Record& r) {
    if (r.type == 'c') {
      out_.settings.emplace(r.key, text(r));
    } else if (is_number_type(r.type) && r.repeat == 1 && r.struct_size == type_size(r.type)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9g", numbers(r).front());
      out_.settings.emplace(r.key, buf);
    }
  }

  // Records in [begin, end) at nesting `depth`; `stream` is the enclosing STRM's properties.
  void level(std::size_t begin, std::size_t end, int depth, const std::string& device,
             StreamProps* stream) {
    if (depth > limits_.max_nesting) {
      fail(begin, "", "nesting deeper than " + std::to_string(limits_.max_nesting) + " levels");
    }
    std::string dev = device;
    std::size_t at = begin;
    while (at < end) {
      if (all_zero(at, end)) {
        break;  // reserved space (the udta box is zero-filled after its last record)
      }
      const Record r = header(at, end);
      if (r.type == 0) {
        if (r.struct_size == 0 && r.repeat == 0 && r.key == "    ") {
          at = r.next;  // blank filler
          continue;
        }
        if (r.key == "STRM") {
          StreamProps props;
          level(r.data, r.data + r.bytes, depth + 1, dev, &props);
        } else {
          level(r.data, r.data + r.bytes, depth + 1, dev, stream);
        }
      } else if (r.type == '?') {
        const std::string t = stream != nullptr ? stream->complex_type : std::string();
        if (t.empty()) {
          fail(r.at, r.key, "a TYPE record before this complex ('?') record");
        }
        const std::size_t sz = complex_size(t, r);
        if (sz != 0 && sz != r.struct_size) {
          fail(r.at, r.key,
               "structure size " + std::to_string(sz) + " from TYPE '" + t + "', found " +
                   std::to_string(r.struct_size));
        }
      } else if (r.key == "DVNM") {
        dev = text(r);
      } else if (stream != nullptr && expected_elements(r.key) > 0) {
        data_record(r, dev, *stream);
      } else {
        if (stream != nullptr) {
          property(r, *stream);
        }
        setting(r);
      }
      at = r.next;
    }
  }

  const std::uint8_t* d_;
  std::size_t n_;
  const GpmfWhere& where_;
  const GpmfLimits& limits_;
  GpmfPayload out_;
};

}  // namespace

GpmfFormatError::GpmfFormatError(std::string file, std::size_t payload, std::size_t offset,
                                 std::string fourcc, const std::string& problem)
    : std::runtime_error(compose(file, payload, offset, fourcc, problem)),
      file_(std::move(file)),
      payload_(payload),
      offset_(offset),
      fourcc_(std::move(fourcc)) {}

GpmfPayload parse_gpmf_payload(const std::uint8_t* data, std::size_t size, const GpmfWhere& where,
                               const GpmfLimits& limits) {
  if (data == nullptr && size > 0) {
    throw GpmfFormatError(where.file, where.payload, 0, "", "no data");
  }
  return Parser(data, size, where, limits).run();
}

}  // namespace dvs::core
