// A GoPro file's GPMF payloads joined into per-key series, their sample clock, axis map and
// in-camera stabilization (FORMATS.md (h)).
#include "dvs/core/sensors/gpmf_telemetry.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dvs/core/sensors/axis_map.hpp"

namespace dvs::core {
namespace {

std::string lower(std::string s) {
  for (char& c : s) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

// ORIN -> ORIO as a matrix: row i takes the stored column whose letter is ORIO's i-th, negated
// when ORIN writes it in lower case.
Eigen::Matrix3d matrix_from_orientations(const std::string& orin, const std::string& orio,
                                         const std::string& source) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    int found = -1;
    for (int j = 0; j < 3; ++j) {
      if (std::toupper(static_cast<unsigned char>(orin[j])) ==
          std::toupper(static_cast<unsigned char>(orio[i]))) {
        found = j;
      }
    }
    if (found < 0 || !std::isupper(static_cast<unsigned char>(orio[i]))) {
      throw std::runtime_error(source + ": GPMF ORIN '" + orin + "' and ORIO '" + orio +
                               "' do not name the same three axes");
    }
    m(i, found) = std::isupper(static_cast<unsigned char>(orin[found])) ? 1.0 : -1.0;
  }
  return m;
}

}  // namespace

const GpmfSeries* GpmfTelemetry::find(const std::string& key) const {
  const auto it = series.find(key);
  return it == series.end() ? nullptr : &it->second;
}

GpmfTelemetry read_gpmf_telemetry(const std::vector<GpmfPacket>& packets,
                                  const std::vector<std::uint8_t>& udta_gpmf,
                                  const std::string& source, const GpmfLimits& limits) {
  GpmfTelemetry t;
  t.source = source;
  if (!udta_gpmf.empty()) {
    t.settings = parse_gpmf_payload(udta_gpmf.data(), udta_gpmf.size(),
                                    {source + " (udta GPMF box)", 0}, limits)
                     .settings;
  }
  for (std::size_t k = 0; k < packets.size(); ++k) {
    const GpmfPacket& p = packets[k];
    if (p.duration_ns <= 0 || (k > 0 && p.start_ns < packets[k - 1].start_ns)) {
      throw std::runtime_error(source + ": gpmd packet " + std::to_string(k) +
                               " has a duration of " + std::to_string(p.duration_ns) +
                               " ns or starts before the previous one");
    }
    GpmfPayload payload = parse_gpmf_payload(p.bytes.data(), p.bytes.size(), {source, k}, limits);
    t.payload_start_ns.push_back(p.start_ns);
    t.payload_duration_ns.push_back(p.duration_ns);
    if (t.device.empty()) {
      for (const GpmfStream& s : payload.streams) {
        if (s.key == "GYRO") {
          t.device = s.device;
          break;
        }
      }
    }
    for (auto& [key, g] : t.series) {
      g.payload_first.push_back(g.count());
      g.stmp_us.emplace_back();
    }
    bool gyro = false;
    for (GpmfStream& s : payload.streams) {
      if (s.device != t.device) {
        continue;  // another device's (a drone's, a Bluetooth sensor's) telemetry
      }
      const auto [it, fresh] = t.series.try_emplace(s.key);
      GpmfSeries& g = it->second;
      if (fresh) {
        g.key = s.key;
        g.name = s.name;
        g.units = s.units;
        g.orin = s.orin;
        g.orio = s.orio;
        g.mtrx = s.mtrx;
        g.elements = s.elements;
        g.payload_first.assign(k + 1, 0);
        g.stmp_us.assign(k + 1, std::nullopt);
      }
      if (!g.stmp_us[k]) {
        g.stmp_us[k] = s.stmp_us;
      }
      g.values.insert(g.values.end(), s.values.begin(), s.values.end());
      gyro = gyro || s.key == "GYRO";
    }
    if (!gyro) {
      throw std::runtime_error(source + ": GPMF payload " + std::to_string(k) +
                               " has no GYRO samples" +
                               (t.device.empty() ? std::string() : " from '" + t.device + "'") +
                               " (a hole in the gyro)");
    }
  }
  for (auto& [key, g] : t.series) {
    g.payload_first.push_back(g.count());
  }
  if (t.find("GYRO") == nullptr || t.find("GYRO")->count() == 0) {
    throw std::runtime_error(source + ": the gpmd track has no GYRO samples");
  }
  return t;
}

TimeNs GpmfClock::sample_time_ns(std::size_t i) const {
  return std::llround(t0_ns + (static_cast<double>(i) + 1.0) * period_ns);
}

GpmfClock fit_gpmf_clock(const GpmfTelemetry& t, const GpmfSeries& s) {
  const std::size_t n = t.payload_start_ns.size();
  std::vector<double> x, y;
  GpmfClock c;
  c.from_stmp = n > 1 && std::all_of(s.stmp_us.begin(), s.stmp_us.end(),
                                     [](const auto& v) { return v.has_value(); });
  if (c.from_stmp) {
    double shift = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      shift +=
          static_cast<double>(t.payload_start_ns[k]) - 1e3 * static_cast<double>(*s.stmp_us[k]);
    }
    shift /= static_cast<double>(n);
    for (std::size_t k = 0; k < n; ++k) {
      x.push_back(static_cast<double>(s.payload_first[k]));
      y.push_back(1e3 * static_cast<double>(*s.stmp_us[k]) + shift);
    }
  } else {
    for (std::size_t k = 0; k <= n; ++k) {
      x.push_back(static_cast<double>(s.payload_first[k]));
      y.push_back(
          k < n ? static_cast<double>(t.payload_start_ns[k])
                : static_cast<double>(t.payload_start_ns[n - 1] + t.payload_duration_ns[n - 1]));
    }
  }
  // Least squares, then the worst boundary dropped while it is more than kOutlierNs off the fit
  // (a first payload cut short by the start of recording, a last one whose MP4 duration runs on
  // to the end of the video: both seen in hero7.mp4), keeping at least 3 boundaries.
  constexpr double kOutlierNs = 25e6;
  std::vector<bool> used(x.size(), true);
  while (true) {
    double m = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (used[i]) {
        m += 1;
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
      }
    }
    const double den = m * sxx - sx * sx;
    if (m < 2 || den <= 0.0) {
      throw std::runtime_error(t.source + ": GPMF " + s.key +
                               ": too few payload boundaries to fit a sample rate");
    }
    c.period_ns = (m * sxy - sx * sy) / den;
    c.t0_ns = (sy - c.period_ns * sx) / m;
    if (!(c.period_ns > 0.0) || !std::isfinite(c.t0_ns)) {
      throw std::runtime_error(t.source + ": GPMF " + s.key +
                               ": the payload times do not increase with the sample count");
    }
    double ss = 0.0;
    std::size_t worst = 0;
    c.max_residual_ns = -1.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (used[i]) {
        const double r = std::abs(y[i] - (c.t0_ns + c.period_ns * x[i]));
        ss += r * r;
        if (r > c.max_residual_ns) {
          c.max_residual_ns = r;
          worst = i;
        }
      }
    }
    c.rms_residual_ns = std::sqrt(ss / m);
    c.boundaries_used = static_cast<std::size_t>(m);
    c.boundaries_total = x.size();
    if (c.max_residual_ns <= kOutlierNs || m <= 3) {
      break;
    }
    used[worst] = false;
  }
  return c;
}

GpmfAxisMap gpmf_axis_map(const GpmfTelemetry& t) {
  const GpmfSeries* g = t.find("GYRO");
  GpmfAxisMap out;
  Eigen::Matrix3d m;
  if (g->mtrx) {
    m = *g->mtrx;
    out.source = "GPMF MTRX (ORIN " + g->orin + " -> ORIO " + g->orio + ")";
  } else if (!g->orin.empty() && !g->orio.empty()) {
    m = matrix_from_orientations(g->orin, g->orio, t.source);
    out.source = "GPMF ORIN " + g->orin + " -> ORIO " + g->orio;
  } else if (lower(g->name) == "gyroscope (z,x,y)") {
    // HERO5 Black / Session: "Data order Z,X,Y" (gpmf-parser README), ORIO's order already.
    m = Eigen::Matrix3d::Identity();
    out.source = "model table: stream '" + g->name + "' (HERO5) stores Z,X,Y";
  } else {
    throw std::runtime_error(
        t.source + ": GPMF gyro stream '" + g->name + "' of '" + gpmf_camera_model(t) +
        "' says neither how its axes sit (no ORIN/MTRX) nor matches a camera dvs knows; "
        "find the orientation with dvs_sync and give it with --orientation or a calibration");
  }
  if (std::abs(m.determinant() - 1.0) > 1e-3 ||
      !(m.transpose() * m).isApprox(Eigen::Matrix3d::Identity(), 1e-3)) {
    throw std::runtime_error(t.source + ": GPMF gyro axis matrix (" + out.source +
                             ") is not a rotation");
  }
  out.camera_from_file = gyroflow_to_camera() * m;
  return out;
}

GpmfStabilization gpmf_stabilization(const GpmfTelemetry& t) {
  GpmfStabilization s;
  const auto eise = t.settings.find("EISE");
  const auto eisa = t.settings.find("EISA");
  if (const GpmfSeries* iori = t.find("IORI"); iori != nullptr && iori->count() > 0) {
    for (std::size_t i = 0; i < iori->count(); ++i) {
      const double* q = &iori->values[4 * i];  // w, x, y, z
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      const double w = std::min(1.0, std::abs(q[0]) / std::max(norm, 1e-12));
      s.max_iori_deg = std::max(s.max_iori_deg, 2.0 * std::acos(w) * 180.0 / std::numbers::pi);
    }
    s.undoable = s.max_iori_deg > 0.5;
  }
  if (eise != t.settings.end() && eise->second == "Y") {
    s.in_camera = true;
    s.evidence = "udta GPMF EISE=Y";
    if (eisa != t.settings.end()) {
      s.evidence += " (EISA '" + eisa->second + "')";
    }
  }
  if (s.undoable) {
    s.in_camera = true;
    char buf[96];
    std::snprintf(buf, sizeof buf, "IORI image orientation up to %.1f deg", s.max_iori_deg);
    s.evidence += (s.evidence.empty() ? "" : ", ") + std::string(buf);
  }
  if (!s.in_camera) {
    s.evidence = eise != t.settings.end()
                     ? "udta GPMF EISE=" + eise->second
                     : std::string("not recorded (no EISE setting, no IORI stream)");
  }
  return s;
}

std::string gpmf_camera_model(const GpmfTelemetry& t) {
  if (const auto it = t.settings.find("MINF"); it != t.settings.end() && !it->second.empty()) {
    return it->second;
  }
  // HERO5 names its device "Camera"; its firmware (the container's tag) is HD5.xx: HERO5.
  const auto fw = t.settings.find("firmware");
  if (fw != t.settings.end() && fw->second.size() > 3 && fw->second.compare(0, 2, "HD") == 0 &&
      std::isdigit(static_cast<unsigned char>(fw->second[2])) && fw->second[3] == '.') {
    return "HERO" + fw->second.substr(2, 1) + " (firmware " + fw->second + ")";
  }
  return t.device;
}

}  // namespace dvs::core
