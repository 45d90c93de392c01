// io/png.h, the project's one PNG codec: lossless 16-bit round trips in memory (a real FLIR frame too),
// RGB images that libpng reads back, and InputErrors naming the source for what is not a 16-bit grey PNG.
#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <cstring>
#include <random>

#include "test_session_util.h"
#include "thermomap/io/png.h"
#include "thermomap/io/thermal_image.h"

using namespace thermomap;
using thermomap::testutil::errorOf;

namespace {

// Decodes any PNG with libpng's simplified API (independent of the code under test).
bool readBack(const std::vector<std::uint8_t>& bytes, png_uint_32 format, std::vector<std::uint8_t>& pixels,
              png_uint_32& w, png_uint_32& h) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size())) return false;
  img.format = format;
  pixels.resize(PNG_IMAGE_SIZE(img));
  w = img.width;
  h = img.height;
  return png_image_finish_read(&img, nullptr, pixels.data(), 0, nullptr) != 0;
}

// A 16-bit grey PNG written by hand: each row's filter type from `filters` (cycled) over random filtered bytes
// (any bytes are a valid image), the zlib stream split into `idats` IDAT chunks, a tEXt chunk before them.
std::vector<std::uint8_t> handMadePng16(int w, int h, const std::vector<int>& filters, int idats, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back(std::uint8_t(filters[std::size_t(y) % filters.size()]));
    for (int x = 0; x < 2 * w; ++x) raw.push_back(std::uint8_t(rng()));
  }
  uLongf zlen = compressBound(uLong(raw.size()));
  std::vector<std::uint8_t> z(zlen);
  compress2(z.data(), &zlen, raw.data(), uLong(raw.size()), 6);
  z.resize(zlen);
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  auto chunk = [&](const char* type, const std::vector<std::uint8_t>& body) {
    const std::uint32_t n = std::uint32_t(body.size());
    for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(n >> s));
    const std::size_t at = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), body.begin(), body.end());
    const std::uint32_t crc = std::uint32_t(crc32(0, out.data() + at, uInt(4 + n)));
    for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(crc >> s));
  };
  std::vector<std::uint8_t> ihdr;
  for (std::uint32_t v : {std::uint32_t(w), std::uint32_t(h)})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back(std::uint8_t(v >> s));
  ihdr.insert(ihdr.end(), {16, 0, 0, 0, 0});
  chunk("IHDR", ihdr);
  chunk("tEXt", {'a', 0, 'b'});
  const std::size_t part = (z.size() + std::size_t(idats) - 1) / std::size_t(idats);
  for (std::size_t b = 0; b < z.size(); b += part)
    chunk("IDAT", std::vector<std::uint8_t>(z.begin() + std::ptrdiff_t(b),
                                            z.begin() + std::ptrdiff_t(std::min(z.size(), b + part))));
  chunk("IEND", {});
  return out;
}

}  // namespace

// decodePng16's libdeflate path (plain non-interlaced files) gives libpng's samples for every filter type, split
// IDATs and ancillary chunks, and leaves damaged files to libpng's errors.
TEST(Png, Grey16FastPathMatchesLibpng) {
  const std::vector<std::vector<int>> filter_sets = {{0}, {1}, {2}, {3}, {4}, {4, 3, 2, 1, 0}, {2, 4, 1, 3}};
  std::uint32_t seed = 1;
  for (const auto& filters : filter_sets)
    for (int idats : {1, 3})
      for (auto [w, h] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{640, 8}}) {
        const std::vector<std::uint8_t> png = handMadePng16(w, h, filters, idats, seed++);
        int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
        std::vector<std::uint16_t> fast, ref;
        decodePng16(png.data(), png.size(), "mem", w1, h1, fast);
        decodePng16Libpng(png.data(), png.size(), "mem", w2, h2, ref);
        EXPECT_EQ(w1, w2);
        EXPECT_EQ(h1, h2);
        EXPECT_EQ(w1, w);
        EXPECT_EQ(h1, h);
        EXPECT_EQ(fast, ref) << "filters " << filters[0] << " ... idats " << idats << " " << w << "x" << h;
      }
  // The encoder's own files (filter Sub) at every level.
  std::vector<std::uint16_t> g(std::size_t(300) * 17);
  std::mt19937 rng(9);
  for (auto& v : g) v = std::uint16_t(rng() & 0x3fff);
  for (int level : {0, 1, 6, 9}) {
    const std::vector<std::uint8_t> png = encodePng16(g.data(), 300, 17, level);
    int w = 0, h = 0;
    std::vector<std::uint16_t> fast;
    decodePng16(png.data(), png.size(), "mem", w, h, fast);
    EXPECT_EQ(fast, g) << "level " << level;
  }
  // A flipped bit in the compressed data or a CRC: the same outcome as libpng's (an error here).
  std::vector<std::uint8_t> png = handMadePng16(37, 23, {1, 4}, 1, 77);
  for (std::size_t at : {std::size_t(60), png.size() - 14}) {
    std::vector<std::uint8_t> bad = png;
    bad[at] ^= 0x10;
    int w = 0, h = 0;
    std::vector<std::uint16_t> a, b;
    const std::string ea = errorOf([&] { decodePng16(bad.data(), bad.size(), "bad", w, h, a); });
    const std::string eb = errorOf([&] { decodePng16Libpng(bad.data(), bad.size(), "bad", w, h, b); });
    EXPECT_EQ(ea, eb) << "byte " << at;
    EXPECT_EQ(a, b) << "byte " << at;
  }
}

TEST(Png, Grey16RoundTripIsLossless) {
  const int w = 37, h = 23;
  std::vector<std::uint16_t> g(std::size_t(w) * h);
  std::mt19937 rng(4);
  for (auto& v : g) v = std::uint16_t(rng());
  g[0] = 0;
  g[1] = 65535;
  g[2] = 0x0102;  // catches swapped bytes
  for (int level : {0, 1, 9}) {
    const std::vector<std::uint8_t> png = encodePng16(g.data(), w, h, level);
    int dw = 0, dh = 0;
    std::vector<std::uint16_t> back;
    decodePng16(png.data(), png.size(), "mem", dw, dh, back);
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
    EXPECT_EQ(back, g) << "level " << level;
  }
  // libpng itself reads the samples back (big-endian in the file).
  const std::vector<std::uint8_t> png = encodePng16(g.data(), w, h);
  std::vector<std::uint8_t> px;
  png_uint_32 rw = 0, rh = 0;
  ASSERT_TRUE(readBack(png, PNG_FORMAT_LINEAR_Y, px, rw, rh));
  EXPECT_EQ(rw, png_uint_32(w));
  EXPECT_EQ(rh, png_uint_32(h));
}

TEST(Png, RealFlirFrameRoundTrip) {
  const ThermalFrame f = readThermalTiff(testutil::sharedData("thermal/flirpy_duo_pro_r_raw.tiff"));
  ASSERT_GT(f.counts.size(), 10000u);
  const std::vector<std::uint8_t> png = encodePng16(f.counts.data(), f.width, f.height);
  EXPECT_LT(png.size(), f.counts.size() * 2) << "compressed";
  int w = 0, h = 0;
  std::vector<std::uint16_t> back;
  decodePng16(png.data(), png.size(), "duo", w, h, back);
  EXPECT_EQ(w, f.width);
  EXPECT_EQ(h, f.height);
  EXPECT_EQ(back, f.counts);
  EXPECT_EQ(decodeThermalPng(png.data(), png.size(), "duo").counts, f.counts);
}

TEST(Png, Rgb8IsReadByLibpng) {
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::uint8_t(i * 7);
  const std::vector<std::uint8_t> png = encodePngRgb8(rgb.data(), w, h);
  std::vector<std::uint8_t> px;
  png_uint_32 rw = 0, rh = 0;
  ASSERT_TRUE(readBack(png, PNG_FORMAT_RGB, px, rw, rh));
  EXPECT_EQ(rw, png_uint_32(w));
  EXPECT_EQ(rh, png_uint_32(h));
  EXPECT_EQ(px, rgb);
}

TEST(Png, WrongKindsAreInputErrorsNamingTheSource) {
  int w = 0, h = 0;
  std::vector<std::uint16_t> g;
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
  const std::string sig = errorOf([&] { decodePng16(text.data(), text.size(), "blob 7", w, h, g); });
  EXPECT_NE(sig.find("blob 7"), std::string::npos) << sig;
  EXPECT_NE(sig.find("signature"), std::string::npos) << sig;
  // An 8-bit RGB image is not a thermal frame.
  std::vector<std::uint8_t> rgb(4 * 4 * 3, 100);
  const std::vector<std::uint8_t> colour = encodePngRgb8(rgb.data(), 4, 4);
  const std::string depth = errorOf([&] { decodePng16(colour.data(), colour.size(), "blob 8", w, h, g); });
  EXPECT_NE(depth.find("blob 8"), std::string::npos) << depth;
  EXPECT_NE(depth.find("bit depth 8"), std::string::npos) << depth;
  EXPECT_NE(depth.find("RGB"), std::string::npos) << depth;
  // Truncated data.
  std::vector<std::uint16_t> frame(64 * 64, 1234);
  std::vector<std::uint8_t> png = encodePng16(frame.data(), 64, 64);
  png.resize(png.size() / 2);
  const std::string cut = errorOf([&] { decodePng16(png.data(), png.size(), "blob 9", w, h, g); });
  EXPECT_NE(cut.find("blob 9"), std::string::npos) << cut;
  // An unwritable file.
  const std::string file = errorOf([&] { writePngFile("/nonexistent-dir/x.png", colour); });
  EXPECT_NE(file.find("/nonexistent-dir/x.png"), std::string::npos) << file;
}
