// The GPMF KLV parser on payloads built here byte by byte from the format's rules (gpmf-parser
// README): scaling, nesting, properties, and a clear error for every malformed size and level.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "dvs/core/sensors/gpmf.hpp"
#include "dvs/core/sensors/gpmf_telemetry.hpp"

namespace dvs::core {
namespace {

using Bytes = std::vector<std::uint8_t>;

// One KLV record: key, type, structure size, repeat, data (padded to 32 bits).
Bytes klv(const std::string& key, char type, int size, int repeat, const Bytes& data) {
  Bytes b(key.begin(), key.end());
  b.push_back(static_cast<std::uint8_t>(type));
  b.push_back(static_cast<std::uint8_t>(size));
  b.push_back(static_cast<std::uint8_t>(repeat >> 8));
  b.push_back(static_cast<std::uint8_t>(repeat & 0xff));
  b.insert(b.end(), data.begin(), data.end());
  while (b.size() % 4 != 0) {
    b.push_back(0);
  }
  return b;
}

Bytes nest(const std::string& key, const std::vector<Bytes>& children) {
  Bytes body;
  for (const Bytes& c : children) {
    body.insert(body.end(), c.begin(), c.end());
  }
  return klv(key, 0, 4, static_cast<int>(body.size() / 4), body);
}

Bytes text(const std::string& key, const std::string& s) {
  return klv(key, 'c', 1, static_cast<int>(s.size()), Bytes(s.begin(), s.end()));
}

Bytes shorts(const std::vector<int>& v) {
  Bytes b;
  for (const int x : v) {
    b.push_back(static_cast<std::uint8_t>((x >> 8) & 0xff));
    b.push_back(static_cast<std::uint8_t>(x & 0xff));
  }
  return b;
}

Bytes u32(std::uint32_t v) {
  return {static_cast<std::uint8_t>(v >> 24), static_cast<std::uint8_t>(v >> 16),
          static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
}

// A camera payload: DEVC { DVNM, STRM { TSMP, STNM, SIUN, SCAL, GYRO } }.
Bytes gyro_payload(const std::vector<int>& raw, int scale, std::uint32_t tsmp) {
  return nest("DEVC",
              {text("DVNM", "Camera"),
               nest("STRM", {klv("TSMP", 'L', 4, 1, u32(tsmp)), text("STNM", "Gyroscope (z,x,y)"),
                             text("SIUN", "rad/s"), klv("SCAL", 's', 2, 1, shorts({scale})),
                             klv("GYRO", 's', 6, static_cast<int>(raw.size() / 3), shorts(raw))})});
}

GpmfPayload parse(const Bytes& b) {
  return parse_gpmf_payload(b.data(), b.size(), {"test.mp4", 3});
}

// The error for `b`, which must be refused.
GpmfFormatError refusal(const Bytes& b) {
  try {
    parse(b);
  } catch (const GpmfFormatError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted a malformed payload";
  return GpmfFormatError("", 0, 0, "", "");
}

TEST(Gpmf, ScaledSamplesAndStreamProperties) {
  const GpmfPayload p = parse(gyro_payload({100, -200, 300, 1000, 0, -1000}, 100, 2));
  ASSERT_EQ(p.streams.size(), 1u);
  const GpmfStream& s = p.streams[0];
  EXPECT_EQ(s.device, "Camera");
  EXPECT_EQ(s.key, "GYRO");
  EXPECT_EQ(s.name, "Gyroscope (z,x,y)");
  EXPECT_EQ(s.units, "rad/s");
  EXPECT_EQ(s.tsmp, 2u);
  ASSERT_EQ(s.count(), 2u);
  EXPECT_DOUBLE_EQ(s.values[0], 1.0);
  EXPECT_DOUBLE_EQ(s.values[1], -2.0);
  EXPECT_DOUBLE_EQ(s.values[5], -10.0);
}

TEST(Gpmf, PerElementScaleOrientationAndMatrix) {
  Bytes mtrx;
  for (const float f : {0.f, 0.f, 1.f, 0.f, -1.f, 0.f, 1.f, 0.f, 0.f}) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    const Bytes b = u32(u);
    mtrx.insert(mtrx.end(), b.begin(), b.end());
  }
  const Bytes b =
      nest("DEVC", {text("DVNM", "Hero7 Black"),
                    nest("STRM", {klv("SCAL", 's', 2, 3, shorts({1, 2, 4})), text("ORIN", "YxZ"),
                                  text("ORIO", "ZXY"), klv("MTRX", 'f', 36, 1, mtrx),
                                  klv("GYRO", 's', 6, 1, shorts({8, 8, 8}))})});
  const GpmfStream s = parse(b).streams.at(0);
  EXPECT_EQ(s.orin, "YxZ");
  EXPECT_EQ(s.orio, "ZXY");
  ASSERT_TRUE(s.mtrx);
  EXPECT_EQ((*s.mtrx)(0, 2), 1.0);
  EXPECT_EQ((*s.mtrx)(1, 1), -1.0);
  EXPECT_DOUBLE_EQ(s.values[0], 8.0);
  EXPECT_DOUBLE_EQ(s.values[1], 4.0);
  EXPECT_DOUBLE_EQ(s.values[2], 2.0);
}

TEST(Gpmf, ZeroFilledReserveAndSettingsOutsideStreams) {
  Bytes b = nest("DEVC", {text("MINF", "HERO7 Black"), text("EISE", "Y")});
  b.resize(b.size() + 64, 0);
  const GpmfPayload p = parse(b);
  EXPECT_EQ(p.settings.at("MINF"), "HERO7 Black");
  EXPECT_EQ(p.settings.at("EISE"), "Y");
}

TEST(Gpmf, EveryMalformedSizeAndLevelIsRefusedByName) {
  const Bytes good = gyro_payload({1, 2, 3}, 1, 1);
  {
    Bytes b = good;
    b.resize(b.size() - 4);  // the last record's data cut short; the DEVC claims more
    const GpmfFormatError e = refusal(b);
    EXPECT_EQ(e.payload(), 3u);
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_EQ(e.fourcc(), "DEVC");
    EXPECT_NE(std::string(e.what()).find("test.mp4: GPMF payload 3, byte 0, DEVC"),
              std::string::npos)
        << e.what();
  }
  {
    Bytes b = good;
    b[8] = 0x01;  // DVNM's key (the first record inside DEVC) starts with a control byte
    const GpmfFormatError e = refusal(b);
    EXPECT_EQ(e.offset(), 8u);
    EXPECT_NE(std::string(e.what()).find("printable ASCII"), std::string::npos) << e.what();
  }
  // GYRO with 2 values per sample.
  EXPECT_EQ(
      refusal(nest("DEVC", {nest("STRM", {klv("GYRO", 's', 4, 1, shorts({1, 2}))})})).fourcc(),
      "GYRO");
  // A structure size that is not a multiple of its type.
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {klv("GYRO", 's', 5, 1, Bytes(5, 0))})})).fourcc(),
            "GYRO");
  // SCAL with 2 divisors for 3 elements, and a zero divisor.
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {klv("SCAL", 's', 2, 2, shorts({1, 1})),
                                                klv("GYRO", 's', 6, 1, shorts({1, 2, 3}))})}))
                .fourcc(),
            "GYRO");
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {klv("SCAL", 's', 2, 1, shorts({0}))})})).fourcc(),
            "SCAL");
  // TSMP of the wrong type, ORIN of two letters.
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {klv("TSMP", 's', 2, 1, shorts({1}))})})).fourcc(),
            "TSMP");
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {text("ORIN", "Yx")})})).fourcc(), "ORIN");
  // Nesting deeper than the limit.
  Bytes deep = klv("GYRO", 's', 6, 1, shorts({1, 2, 3}));
  for (int i = 0; i < 12; ++i) {
    deep = nest("DEVC", {deep});
  }
  EXPECT_NE(std::string(refusal(deep).what()).find("nesting deeper"), std::string::npos);
  // A length that is not 32-bit aligned; a complex record without TYPE.
  Bytes odd = good;
  odd.push_back(0);
  EXPECT_NE(std::string(refusal(odd).what()).find("32-bit aligned"), std::string::npos);
  EXPECT_EQ(refusal(nest("DEVC", {nest("STRM", {klv("KBAT", '?', 4, 1, Bytes(4, 0))})})).fourcc(),
            "KBAT");
}

TEST(GpmfTelemetry, ClockFittedOverPayloadBoundariesAndHerO5AxisTable) {
  // Three payloads of 1 s holding 400, 398 and 402 samples: 400 Hz, first sample at 0.
  std::vector<GpmfPacket> packets;
  std::uint32_t total = 0;
  for (int k = 0; k < 3; ++k) {
    const int n = k == 0 ? 400 : k == 1 ? 398 : 402;
    total += static_cast<std::uint32_t>(n);
    GpmfPacket p;
    p.bytes = gyro_payload(std::vector<int>(3 * static_cast<std::size_t>(n), 1), 1, total);
    p.start_ns = k * 1'000'000'000LL;
    p.duration_ns = 1'000'000'000LL;
    packets.push_back(std::move(p));
  }
  const GpmfTelemetry t = read_gpmf_telemetry(packets, {}, "synthetic.mp4");
  const GpmfSeries& g = *t.find("GYRO");
  ASSERT_EQ(g.count(), 1200u);
  EXPECT_EQ(g.payload_first, (std::vector<std::size_t>{0, 400, 798, 1200}));
  const GpmfClock c = fit_gpmf_clock(t, g);
  EXPECT_NEAR(c.rate_hz(), 400.0, 1.0);
  EXPECT_LT(c.max_residual_ns, 6e6);
  const GpmfAxisMap m = gpmf_axis_map(t);
  EXPECT_NE(m.source.find("HERO5"), std::string::npos);
}

}  // namespace
}  // namespace dvs::core
