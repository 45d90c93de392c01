// FLIR FFF / SEQ: the real Duo Pro R frame against its ExifTool dump, both byte orders, SEQ splitting,
// truncated input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "test_session_util.h"
#include <cstring>
#include <random>

#include "thermomap/io/flir_fff.h"
#include "thermomap/io/thermal_image.h"

using namespace thermomap;
using thermomap::testutil::errorOf;

namespace {

const std::string kFff = testutil::sharedData("thermal/flirpy_duo_pro_r_frame.fff");

FlirFrame syntheticFrame(int w, int h, int seed) {
  FlirFrame f;
  f.raw.width = w;
  f.raw.height = h;
  for (int i = 0; i < w * h; ++i) f.raw.counts.push_back(std::uint16_t(1000 + seed * 7 + i * 13));
  f.camera.planck = {15000.5, 1350.25, 1.5, -100, 0.0125};
  f.camera.emissivity = 0.875;
  f.camera.reflected_temp_k = 290.5;
  f.camera.atmospheric_temp_k = 280.25;
  f.camera.object_distance_m = 3.5;
  f.camera.relative_humidity = 0.5;
  f.camera.camera_model = "A65";
  f.camera.camera_serial_number = "12345";
  f.camera.raw_value_median = 1234;
  f.camera.raw_value_range = 99;
  return f;
}

}  // namespace

TEST(FlirFff, RealDuoProRFrameMatchesExifDump) {
  ASSERT_TRUE(std::filesystem::exists(kFff)) << kFff;
  const FlirFrame f = readFlirFff(kFff);
  EXPECT_TRUE(f.header_big_endian);   // "FFF\0" header and directory are big-endian...
  EXPECT_FALSE(f.raw_big_endian);     // ...the records themselves little-endian
  EXPECT_FALSE(f.raw_was_png);
  ASSERT_EQ(f.raw.width, 640);
  ASSERT_EQ(f.raw.height, 512);
  ASSERT_EQ(f.raw.counts.size(), 640u * 512u);
  ASSERT_TRUE(f.has_camera_info);
  const FlirCameraInfo& c = f.camera;
  // Values from flirpy_duo_pro_r_frame_exif.txt.
  EXPECT_DOUBLE_EQ(c.planck.R1, 364058);
  EXPECT_DOUBLE_EQ(c.planck.B, 1428);
  EXPECT_DOUBLE_EQ(c.planck.F, 1);
  EXPECT_DOUBLE_EQ(c.planck.O, -228);
  EXPECT_DOUBLE_EQ(c.planck.R2, 1);
  EXPECT_NEAR(c.emissivity, 0.94, 1e-3);
  EXPECT_NEAR(c.reflected_temp_k - 273.15, 20.0, 1e-4);
  EXPECT_NEAR(c.atmospheric_temp_k - 273.15, 20.0, 1e-4);
  EXPECT_NEAR(c.ir_window_temp_k - 273.15, 22.0, 1e-4);
  EXPECT_NEAR(c.ir_window_transmission, 1.0, 1e-6);
  EXPECT_NEAR(c.relative_humidity, 0.30, 1e-6);
  EXPECT_NEAR(c.object_distance_m, 50.0, 1e-6);
  EXPECT_NEAR(c.atmospheric_trans_alpha1, 0.006569, 1e-7);
  EXPECT_NEAR(c.atmospheric_trans_alpha2, 0.012620, 1e-7);
  EXPECT_NEAR(c.atmospheric_trans_beta1, -0.002276, 1e-7);
  EXPECT_NEAR(c.atmospheric_trans_beta2, -0.006670, 1e-7);
  EXPECT_NEAR(c.atmospheric_trans_x, 1.9, 1e-6);
  EXPECT_EQ(c.camera_model, "Duo Pro R");
  EXPECT_EQ(c.camera_part_number, "83402-1201");
  EXPECT_EQ(c.camera_serial_number, "8340357");
  EXPECT_EQ(c.camera_software, "V01.01.08");
  EXPECT_EQ(c.raw_value_median, 2681);  // the camera's own figure
  EXPECT_EQ(c.raw_value_range, 116);

  // The pixels agree with the camera's summary: range exactly, median near the camera's 2681 (the camera
  // computes its median its own way; the exact pixel median is 2699).
  const auto [mn, mx] = std::minmax_element(f.raw.counts.begin(), f.raw.counts.end());
  EXPECT_EQ(int(*mx) - int(*mn), 116);
  std::vector<std::uint16_t> s = f.raw.counts;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  const int median = s[s.size() / 2];
  EXPECT_NEAR(median, 2681, 25);

  // Celsius through the camera's Planck constants: a November midday outdoor scene.
  const Radiometry r = f.radiometry();
  EXPECT_EQ(r.mode, Radiometry::Mode::Planck);
  EXPECT_DOUBLE_EQ(r.planck.R1, 364058);
  EXPECT_DOUBLE_EQ(r.emissivity, c.emissivity);
  std::vector<float> kelvin(f.raw.counts.size());
  r.countsToKelvin(f.raw.counts.data(), kelvin.data(), kelvin.size());
  const auto [kmin, kmax] = std::minmax_element(kelvin.begin(), kelvin.end());
  const double cmin = *kmin - kZeroCelsiusK, cmax = *kmax - kZeroCelsiusK;
  const double cmed = r.countsToKelvin(median) - kZeroCelsiusK;
  EXPECT_GT(cmin, -15.0);
  EXPECT_LT(cmax, 35.0);
  EXPECT_GT(cmed, 0.0);
  EXPECT_LT(cmed, 25.0);
  EXPECT_GT(cmax - cmin, 0.5);   // 116 counts span a few kelvin, not nothing...
  EXPECT_LT(cmax - cmin, 15.0);  // ...and not tens of kelvin
  // Black-body check of the closed form on one count, with emissivity 1 (no reflection correction).
  Radiometry bb = r;
  bb.emissivity = 1.0;
  const double S = 2699;
  const double expected = 1428.0 / std::log(364058.0 / (1.0 * (S - 228.0)) + 1.0);
  EXPECT_NEAR(bb.countsToKelvin(S), expected, 1e-6);
  std::printf("FFF: raw %d..%d median %d -> %.2f..%.2f C, median %.2f C\n", *mn, *mx, median, cmin, cmax, cmed);
}

TEST(FlirFff, BothByteOrdersRoundTrip) {
  const FlirFrame f = syntheticFrame(5, 3, 1);
  for (bool hbe : {false, true})
    for (bool rbe : {false, true}) {
      const auto bytes = encodeFlirFff(f, hbe, rbe);
      const FlirFrame g = parseFlirFff(bytes.data(), bytes.size(), "synthetic.fff");
      EXPECT_EQ(g.header_big_endian, hbe);
      EXPECT_EQ(g.raw_big_endian, rbe);
      EXPECT_EQ(g.raw.width, 5);
      EXPECT_EQ(g.raw.height, 3);
      EXPECT_EQ(g.raw.counts, f.raw.counts);
      EXPECT_FLOAT_EQ(float(g.camera.planck.R1), 15000.5f);
      EXPECT_FLOAT_EQ(float(g.camera.planck.B), 1350.25f);
      EXPECT_FLOAT_EQ(float(g.camera.planck.F), 1.5f);
      EXPECT_DOUBLE_EQ(g.camera.planck.O, -100);
      EXPECT_FLOAT_EQ(float(g.camera.planck.R2), 0.0125f);
      EXPECT_FLOAT_EQ(float(g.camera.emissivity), 0.875f);
      EXPECT_FLOAT_EQ(float(g.camera.reflected_temp_k), 290.5f);
      EXPECT_EQ(g.camera.camera_model, "A65");
      EXPECT_EQ(g.camera.raw_value_median, 1234);
      EXPECT_EQ(g.record_size, bytes.size());
    }
}

TEST(FlirSeq, ConcatenatedRecordsSplitWithPadding) {
  testutil::TempDir tmp("seq");
  std::vector<std::uint8_t> seq;
  for (int k = 0; k < 3; ++k) {
    const auto rec = encodeFlirFff(syntheticFrame(4, 2, k), k != 1, k == 2);
    seq.insert(seq.end(), rec.begin(), rec.end());
    if (k == 0) seq.insert(seq.end(), 7, 0);  // padding between records
  }
  // The real frame as a 4th record.
  const std::string real = testutil::readText(kFff);
  ASSERT_FALSE(real.empty());
  seq.insert(seq.end(), real.begin(), real.end());
  testutil::writeText(tmp / "x.seq", std::string(seq.begin(), seq.end()));
  const auto frames = readFlirSeq(tmp / "x.seq");
  ASSERT_EQ(frames.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(frames[k].raw.counts, syntheticFrame(4, 2, k).raw.counts) << k;
    EXPECT_EQ(frames[k].raw.index, std::uint64_t(k));
  }
  EXPECT_EQ(frames[3].raw.width, 640);
  EXPECT_EQ(frames[3].camera.camera_model, "Duo Pro R");
  EXPECT_EQ(frames[3].record_offset, seq.size() - real.size());
}

TEST(FlirFff, BadInputNamesFileAndOffset) {
  testutil::TempDir tmp("fffbad");
  const std::string real = testutil::readText(kFff);
  ASSERT_GT(real.size(), 100000u);
  testutil::writeText(tmp / "cut.fff", real.substr(0, 100000));
  const std::string cut = [&] {
    try {
      readFlirFff(tmp / "cut.fff");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("<none>");
  }();
  EXPECT_NE(cut.find("cut.fff"), std::string::npos) << cut;
  EXPECT_NE(cut.find("offset"), std::string::npos) << cut;
  testutil::writeText(tmp / "empty.fff", "");
  EXPECT_NE(errorOf([&] { readFlirFff(tmp / "empty.fff"); }).find("empty"), std::string::npos);
  testutil::writeText(tmp / "png.fff", std::string(200, 'x'));
  EXPECT_NE(errorOf([&] { readFlirFff(tmp / "png.fff"); }).find("FFF signature"), std::string::npos);
  // A directory entry pointing past the end.
  auto bytes = encodeFlirFff(syntheticFrame(4, 2, 0), true, true);
  bytes[64 + 12] = 0x7f;  // record offset of entry 0, big-endian high byte
  const std::string msg = errorOf([&] { parseFlirFff(bytes.data(), bytes.size(), "bad.fff"); });
  EXPECT_NE(msg.find("bad.fff"), std::string::npos) << msg;
  EXPECT_NE(msg.find("past the end"), std::string::npos) << msg;
}

TEST(FlirFff, EmbeddedPngRawImage) {
  // Newer FLIR cameras store the raw record as a PNG whose 16-bit samples are little-endian (against the
  // PNG rule). Build such a record: 64-byte header, one directory entry, raw record header + PNG.
  testutil::TempDir tmp("fffpng");
  ThermalFrame raw;
  raw.width = 6;
  raw.height = 4;
  for (int i = 0; i < 24; ++i) raw.counts.push_back(std::uint16_t(0x1234 + 97 * i));
  ThermalFrame swapped = raw;
  for (auto& v : swapped.counts) v = std::uint16_t(v >> 8 | v << 8);
  writeThermalPng(tmp / "raw.png", swapped);
  const std::string png = testutil::readText(tmp / "raw.png");
  std::vector<std::uint8_t> rec(32, 0);
  rec[0] = 2;  // little-endian record byte-order mark
  rec[2] = 6;
  rec[4] = 4;
  rec.insert(rec.end(), png.begin(), png.end());
  std::vector<std::uint8_t> fff(64 + 32, 0);
  std::memcpy(fff.data(), "FFF\0", 4);
  auto be32 = [&](std::size_t off, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) fff[off + std::size_t(i)] = std::uint8_t(v >> (24 - 8 * i));
  };
  be32(20, 100);
  be32(24, 64);
  be32(28, 1);
  fff[64 + 1] = 1;  // type 1 = raw data (big-endian uint16)
  be32(64 + 12, std::uint32_t(fff.size()));
  be32(64 + 16, std::uint32_t(rec.size()));
  fff.insert(fff.end(), rec.begin(), rec.end());
  const FlirFrame f = parseFlirFff(fff.data(), fff.size(), "png.fff");
  EXPECT_TRUE(f.raw_was_png);
  EXPECT_FALSE(f.has_camera_info);
  ASSERT_EQ(f.raw.width, 6);
  ASSERT_EQ(f.raw.height, 4);
  EXPECT_EQ(f.raw.counts, raw.counts);
}

TEST(FlirFff, CorruptedBytesNeverCrash) {
  // Flip bytes in the header, directory and camera-info areas of a small record and truncate it at every
  // length: each attempt either parses or throws InputError, nothing else.
  const auto good = encodeFlirFff(syntheticFrame(8, 4, 2), true, false);
  std::mt19937 rng(42);
  std::size_t parsed = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> b = good;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) {
      const std::size_t at = rng() % 2 ? rng() % 160 : rng() % b.size();
      b[at] = std::uint8_t(rng());
    }
    if (trial % 3 == 0) b.resize(rng() % b.size());
    try {
      parseFlirFff(b.data(), b.size(), "fuzz.fff");
      ++parsed;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("fuzz.fff"), std::string::npos);
      ++rejected;
    }
  }
  EXPECT_GT(parsed, 0u);
  EXPECT_GT(rejected, 0u);
}
