#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "thermomap/mapping/colormap.h"

using namespace thermomap;

namespace {
int luminance(const Rgb8& c) { return (299 * c.r + 587 * c.g + 114 * c.b) / 1000; }
}  // namespace

TEST(Colormap, NamesRoundTrip) {
  for (const std::string& name : colormapNames()) {
    auto cm = colormapFromName(name);
    ASSERT_TRUE(cm) << name;
    EXPECT_EQ(name, colormapName(*cm));
  }
  EXPECT_EQ(colormapFromName("GRAY"), Colormap::Grey);
  EXPECT_EQ(colormapFromName("Iron"), Colormap::Iron);
  EXPECT_FALSE(colormapFromName("jet"));
}

TEST(Colormap, GreyIsLinear) {
  const auto& t = colormapTable(Colormap::Grey);
  for (int i = 0; i < 256; ++i) {
    EXPECT_EQ(t[i].r, i);
    EXPECT_EQ(t[i].g, i);
    EXPECT_EQ(t[i].b, i);
  }
}

TEST(Colormap, BalanceDivergesBlueWhiteRed) {
  const auto& t = colormapTable(Colormap::Balance);
  EXPECT_GT(t[0].b, t[0].r + 20);      // dark blue
  EXPECT_GT(t[255].r, t[255].b + 20);  // dark red
  EXPECT_LT(luminance(t[0]), 60);
  EXPECT_LT(luminance(t[255]), 60);
  EXPECT_GT(luminance(t[128]), 220);  // near white in the middle
  // Lightness rises to the centre and falls after it (diverging).
  for (int i = 8; i < 120; i += 8) EXPECT_GT(luminance(t[i + 8]), luminance(t[i]) - 2) << i;
  for (int i = 136; i < 248; i += 8) EXPECT_LT(luminance(t[i + 8]), luminance(t[i]) + 2) << i;
}

TEST(Colormap, IronIsMonotoneInLightness) {
  const auto& t = colormapTable(Colormap::Iron);
  EXPECT_EQ(t[0], (Rgb8{0, 0, 0}));
  EXPECT_GT(luminance(t[255]), 240);
  for (int i = 0; i + 16 < 256; i += 16) EXPECT_LT(luminance(t[i]), luminance(t[i + 16])) << i;
}

TEST(Colormap, TurboGoesBlueGreenRed) {
  const auto& t = colormapTable(Colormap::Turbo);
  const Rgb8 q1 = t[64], mid = t[128], end = t[240];
  EXPECT_GT(q1.b, q1.r);        // blue-cyan quarter
  EXPECT_GT(mid.g, 200);        // green-yellow middle
  EXPECT_GT(end.r, end.b + 100);  // red end
}

TEST(ColorScale, FixedRangeMapsEndsAndMiddle) {
  ColorScale s;  // default balance, 0..30 C
  EXPECT_DOUBLE_EQ(s.lo_k, 273.15);
  EXPECT_DOUBLE_EQ(s.hi_k, 303.15);
  const auto& t = colormapTable(Colormap::Balance);
  EXPECT_EQ(s.map(273.15), t[0]);
  EXPECT_EQ(s.map(303.15), t[255]);
  EXPECT_EQ(s.map(250.0), t[0]);  // clamped
  EXPECT_EQ(s.map(400.0), t[255]);
  EXPECT_EQ(s.map(288.15), t[128]);
  EXPECT_EQ(s.map(std::numeric_limits<double>::quiet_NaN()), s.nan_color);
  EXPECT_EQ(s.map(std::numeric_limits<double>::infinity()), s.nan_color);
}

TEST(ColorScale, VectorisedMatchesScalar) {
  ColorScale s = ColorScale::fixed(Colormap::Turbo, 280.0, 300.0);
  std::vector<float> k;
  for (int i = 0; i < 1000; ++i) k.push_back(275.f + 0.03f * i);
  k.push_back(std::numeric_limits<float>::quiet_NaN());
  std::vector<Rgb8> out(k.size());
  s.map(k.data(), k.size(), out.data());
  for (std::size_t i = 0; i < k.size(); ++i) EXPECT_EQ(out[i], s.map(k[i])) << i;
}

TEST(ColorScale, StepsGiveDiscreteBands) {
  ColorScale s = ColorScale::fixed(Colormap::Iron, 280.0, 290.0);
  s.steps = 5;
  std::set<int> colours;
  std::vector<float> k;
  for (int i = 0; i <= 1000; ++i) k.push_back(279.f + 0.012f * i);
  std::vector<Rgb8> out(k.size());
  s.map(k.data(), k.size(), out.data());
  for (auto& c : out) colours.insert(c.r << 16 | c.g << 8 | c.b);
  EXPECT_EQ(colours.size(), 5u);
  EXPECT_EQ(s.map(280.0), colormapTable(Colormap::Iron)[0]);
  EXPECT_EQ(s.map(290.0), colormapTable(Colormap::Iron)[255]);
}

TEST(ColorScale, QuantileRangeIgnoresOutliersAndNaN) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(280.f, 290.f);
  std::vector<float> k;
  for (int i = 0; i < 10000; ++i) k.push_back(u(rng));
  for (int i = 0; i < 50; ++i) k.push_back(1000.f);  // hot outliers (0.5%)
  for (int i = 0; i < 50; ++i) k.push_back(std::numeric_limits<float>::quiet_NaN());
  ColorScale s = ColorScale::fromQuantiles(Colormap::Balance, k.data(), k.size(), 0.02, 0.98);
  EXPECT_NEAR(s.lo_k, 280.2, 0.1);
  EXPECT_NEAR(s.hi_k, 289.85, 0.15);
  EXPECT_EQ(s.colormap, Colormap::Balance);
}

TEST(ColorScale, QuantileRangeDegenerateInputs) {
  std::vector<float> same(100, 300.f);
  ColorScale s = ColorScale::fromQuantiles(Colormap::Grey, same.data(), same.size());
  EXPECT_NEAR(s.lo_k, 299.5, 1e-9);
  EXPECT_NEAR(s.hi_k, 300.5, 1e-9);
  std::vector<float> nans(10, std::numeric_limits<float>::quiet_NaN());
  ColorScale d = ColorScale::fromQuantiles(Colormap::Grey, nans.data(), nans.size());
  EXPECT_DOUBLE_EQ(d.lo_k, 273.15);
  EXPECT_DOUBLE_EQ(d.hi_k, 303.15);
}

TEST(ColorScale, CountsImageThroughRadiometry) {
  Radiometry r;  // TLinear 0.04 K/count
  r.kelvin_per_count = 0.04;
  r.offset_k = 0.0;
  std::vector<uint16_t> counts;
  for (int i = 0; i < 640 * 512; ++i) counts.push_back(uint16_t(6800 + (i % 1000)));  // 272..312 K
  ColorScale s = ColorScale::fixed(Colormap::Iron, 280.0, 300.0);
  std::vector<Rgb8> img = s.mapCounts(counts, r);
  ASSERT_EQ(img.size(), counts.size());
  for (std::size_t i = 0; i < counts.size(); i += 997) EXPECT_EQ(img[i], s.map(counts[i] * 0.04)) << i;
}

TEST(ColorScale, IsothermKeepsPaletteInsideTheBandAndGreysTheRest) {
  ColorScale s = ColorScale::fixed(Colormap::Iron, 280.0, 300.0);
  const ColorScale plain = s;
  s.isotherm.mode = IsothermMode::Between;
  s.isotherm.lo_k = 288.0;
  s.isotherm.hi_k = 292.0;
  std::vector<float> k;
  for (int i = 0; i <= 2000; ++i) k.push_back(279.f + 0.011f * i);
  std::vector<Rgb8> out(k.size());
  s.map(k.data(), k.size(), out.data());
  int inside = 0, expected_inside = 0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const bool in = k[i] >= 288.0 && k[i] <= 292.0;
    expected_inside += in;
    EXPECT_EQ(out[i], s.map(k[i])) << i;  // vectorised == scalar
    if (in) {
      EXPECT_EQ(out[i], plain.map(k[i])) << k[i];
      ++inside;
    } else {
      EXPECT_TRUE(out[i].r == out[i].g && out[i].g == out[i].b) << k[i] << " is not grey";
    }
  }
  EXPECT_EQ(inside, expected_inside);
  EXPECT_GT(inside, 0);
  // The grey ramp keeps the order of the values outside the band.
  EXPECT_LT(luminance(s.map(281.0)), luminance(s.map(286.0)));
  s.isotherm.mode = IsothermMode::Above;
  EXPECT_EQ(s.map(299.0), plain.map(299.0));
  EXPECT_NE(s.map(285.0), plain.map(285.0));
  s.isotherm.mode = IsothermMode::Below;
  EXPECT_EQ(s.map(285.0), plain.map(285.0));
  EXPECT_NE(s.map(299.0), plain.map(299.0));
  EXPECT_EQ(s.map(std::nan("")), s.nan_color);
  EXPECT_EQ(isothermModeFromName("BETWEEN"), IsothermMode::Between);
  EXPECT_FALSE(isothermModeFromName("sideways").has_value());
  EXPECT_STREQ(isothermModeName(IsothermMode::Above), "above");
}
