// 16-bit PNG / TIFF: lossless round trips, the real FLIR TIFF, and clear errors for the wrong kind of image.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "test_session_util.h"
#include "thermomap/io/thermal_image.h"

using namespace thermomap;
using thermomap::testutil::errorOf;
using testutil::TempDir;

namespace {

ThermalFrame randomFrame(int w, int h, unsigned seed) {
  ThermalFrame f;
  f.width = w;
  f.height = h;
  f.counts.resize(std::size_t(w) * h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, 65535);
  for (auto& c : f.counts) c = std::uint16_t(d(rng));
  f.counts[0] = 0;
  f.counts[1] = 65535;
  f.counts[2] = 0x0102;  // catches swapped bytes
  return f;
}

// An 8-bit greyscale PNG written with libpng directly (what an ordinary image tool would export).
void write8bitPng(const std::string& path, int w, int h, int colour_type = PNG_COLOR_TYPE_GRAY) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  ASSERT_NE(fp, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, 8, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  const int channels = colour_type == PNG_COLOR_TYPE_RGB ? 3 : 1;
  std::vector<png_byte> row(std::size_t(w) * channels, 128);
  for (int y = 0; y < h; ++y) png_write_row(png, row.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

}  // namespace

TEST(ThermalPng, RoundTripIsLossless) {
  TempDir tmp("png");
  for (int level : {0, 1, 9}) {
    const ThermalFrame f = randomFrame(37, 23, unsigned(level) + 1);
    const std::string path = tmp / ("f" + std::to_string(level) + ".png");
    writeThermalPng(path, f, level);
    const ThermalFrame g = readThermalPng(path);
    ASSERT_EQ(g.width, 37);
    ASSERT_EQ(g.height, 23);
    EXPECT_EQ(g.counts, f.counts) << "level " << level;
    EXPECT_EQ(readThermalImage(path).counts, f.counts);
  }
}

TEST(ThermalPng, SmoothSceneCompresses) {
  // A smooth 14-bit scene compresses well even at level 1 (a cheap filter must not defeat deflate).
  ThermalFrame f;
  f.width = 640, f.height = 512;
  f.counts.resize(640 * 512);
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 640; ++x) f.counts[std::size_t(y) * 640 + x] = std::uint16_t(7000 + x / 8 + y / 16);
  TempDir tmp("pngsmooth");
  writeThermalPng(tmp / "s.png", f, 1);
  EXPECT_LT(std::filesystem::file_size(tmp / "s.png"), 640u * 512u * 2u / 4u);
  EXPECT_EQ(readThermalPng(tmp / "s.png").counts, f.counts);
}

TEST(ThermalTiff, RoundTripIsLossless) {
  TempDir tmp("tiff");
  for (bool compress : {false, true}) {
    const ThermalFrame f = randomFrame(41, 19, compress ? 7u : 8u);
    const std::string path = tmp / (compress ? "c.tiff" : "u.tif");
    writeThermalTiff(path, f, compress);
    const ThermalFrame g = readThermalTiff(path);
    ASSERT_EQ(g.width, 41);
    ASSERT_EQ(g.height, 19);
    EXPECT_EQ(g.counts, f.counts);
    EXPECT_EQ(readThermalImage(path).counts, f.counts);
  }
  // writeThermalImage picks the format from the extension.
  const ThermalFrame f = randomFrame(9, 4, 3);
  writeThermalImage(tmp / "x.tiff", f);
  writeThermalImage(tmp / "x.png", f);
  EXPECT_EQ(readThermalImage(tmp / "x.tiff").counts, f.counts);
  EXPECT_EQ(readThermalImage(tmp / "x.png").counts, f.counts);
  EXPECT_NE(errorOf([&] { writeThermalImage(tmp / "x.jpg", f); }).find("x.jpg"), std::string::npos);
}

TEST(ThermalTiff, RealFlirDuoProRawTiff) {
  const std::string path = testutil::sharedData("thermal/flirpy_duo_pro_r_raw.tiff");
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const ThermalFrame f = readThermalTiff(path);
  ASSERT_EQ(f.width, 640);
  ASSERT_EQ(f.height, 512);
  ASSERT_EQ(f.counts.size(), 640u * 512u);
  EXPECT_EQ(*std::min_element(f.counts.begin(), f.counts.end()), 6743);
  EXPECT_EQ(*std::max_element(f.counts.begin(), f.counts.end()), 7077);
  std::vector<std::uint16_t> sorted = f.counts;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  EXPECT_EQ(sorted[sorted.size() / 2], 6994);
  // And it survives a PNG round trip bit for bit.
  TempDir tmp("tiff2png");
  writeThermalPng(tmp / "duo.png", f);
  EXPECT_EQ(readThermalPng(tmp / "duo.png").counts, f.counts);
}

TEST(ThermalPng, EightBitPngIsAClearError) {
  TempDir tmp("png8");
  write8bitPng(tmp / "eight.png", 16, 8);
  const std::string msg = errorOf([&] { readThermalPng(tmp / "eight.png"); });
  EXPECT_NE(msg.find("eight.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bit depth 8"), std::string::npos) << msg;
  EXPECT_NE(msg.find("16-bit"), std::string::npos) << msg;
  write8bitPng(tmp / "rgb.png", 16, 8, PNG_COLOR_TYPE_RGB);
  const std::string rgb = errorOf([&] { readThermalImage(tmp / "rgb.png"); });
  EXPECT_NE(rgb.find("rgb.png"), std::string::npos) << rgb;
  EXPECT_NE(rgb.find("RGB"), std::string::npos) << rgb;
}

TEST(ThermalPng, BrokenFilesAreInputErrors) {
  TempDir tmp("pngbad");
  const ThermalFrame f = randomFrame(64, 64, 5);
  writeThermalPng(tmp / "full.png", f, 1);
  const std::string bytes = testutil::readText(tmp / "full.png");
  testutil::writeText(tmp / "cut.png", bytes.substr(0, bytes.size() / 2));
  const std::string cut = errorOf([&] { readThermalPng(tmp / "cut.png"); });
  EXPECT_NE(cut.find("cut.png"), std::string::npos) << cut;
  testutil::writeText(tmp / "text.png", "hello, not an image");
  EXPECT_NE(errorOf([&] { readThermalPng(tmp / "text.png"); }).find("signature"), std::string::npos);
  EXPECT_NE(errorOf([&] { readThermalImage(tmp / "text.png"); }).find("text.png"), std::string::npos);
  EXPECT_NE(errorOf([&] { readThermalPng(tmp / "absent.png"); }).find("absent.png"), std::string::npos);
  testutil::writeText(tmp / "cut.tiff", std::string("II*\0", 4) + std::string(20, '\xff'));
  EXPECT_NE(errorOf([&] { readThermalTiff(tmp / "cut.tiff"); }).find("cut.tiff"), std::string::npos);
}
