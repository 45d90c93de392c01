// Float images: bilinear sampling, 2x2-mean downsampling, gradients and pyramids.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "thermomap/geometry/image.h"

using namespace thermomap;

namespace {

ImageF ramp(int w, int h, float a, float b, float c) {
  ImageF img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = a * x + b * y + c;
  return img;
}

ImageF randomImage(int w, int h, unsigned seed) {
  ImageF img(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(6700.f, 7100.f);
  for (auto& v : img.data) v = u(rng);
  return img;
}

double mean(const ImageF& img) {
  return std::accumulate(img.data.begin(), img.data.end(), 0.0) / double(img.data.size());
}

}  // namespace

TEST(Image, FromCountsAndBilinear) {
  const std::vector<uint16_t> counts = {6743, 7077, 100, 65535, 0, 1};
  const ImageF img = ImageF::fromCounts(counts.data(), 3, 2);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  EXPECT_EQ(img.at(0, 0), 6743.f);
  EXPECT_EQ(img.at(2, 0), 100.f);
  EXPECT_EQ(img.at(0, 1), 65535.f);
  EXPECT_EQ(img.at(2, 1), 1.f);
  // At pixel centres bilinear is the pixel; between four pixels it is their weighted mean.
  EXPECT_FLOAT_EQ(img.bilinear(1.f, 0.f), 7077.f);
  EXPECT_FLOAT_EQ(img.bilinear(0.5f, 0.5f), 0.25f * (6743.f + 7077.f + 65535.f + 0.f));
  EXPECT_FLOAT_EQ(img.bilinear(0.25f, 0.f), 0.75f * 6743.f + 0.25f * 7077.f);
  // A linear ramp is reproduced exactly at any sub-pixel position.
  const ImageF r = ramp(20, 10, 1.5f, -2.f, 40.f);
  EXPECT_NEAR(r.bilinear(3.3f, 7.8f), 1.5f * 3.3f - 2.f * 7.8f + 40.f, 1e-4);
}

TEST(Image, DownsampleIsTwoByTwoMean) {
  const ImageF img = randomImage(641, 513, 1);  // odd trailing row/column dropped
  const ImageF half = downsample2x2(img);
  ASSERT_EQ(half.width, 320);
  ASSERT_EQ(half.height, 256);
  for (int y = 0; y < half.height; ++y) {
    for (int x = 0; x < half.width; ++x) {
      const double m = 0.25 * (double(img.at(2 * x, 2 * y)) + img.at(2 * x + 1, 2 * y) + img.at(2 * x, 2 * y + 1) +
                               img.at(2 * x + 1, 2 * y + 1));
      ASSERT_NEAR(half.at(x, y), m, 1e-3) << x << "," << y;
    }
  }
}

TEST(Image, PyramidSizesAndMean) {
  const ImageF img = randomImage(640, 512, 2);
  const Pyramid p = Pyramid::build(img, 4);
  ASSERT_EQ(p.levels.size(), 4u);
  ASSERT_EQ(p.gx.size(), 4u);
  ASSERT_EQ(p.gy.size(), 4u);
  const int widths[] = {640, 320, 160, 80}, heights[] = {512, 256, 128, 64};
  for (int l = 0; l < 4; ++l) {
    EXPECT_EQ(p.levels[l].width, widths[l]);
    EXPECT_EQ(p.levels[l].height, heights[l]);
    EXPECT_EQ(p.gx[l].width, widths[l]);
    EXPECT_EQ(p.gy[l].height, heights[l]);
    // Even sizes: each level keeps the mean of the base.
    EXPECT_NEAR(mean(p.levels[l]), mean(img), 1e-3);
  }
  EXPECT_EQ(p.levels[0].data, img.data);
  // The variance of independent noise drops 4x per level.
  double var0 = 0, var1 = 0;
  const double m = mean(img);
  for (float v : p.levels[0].data) var0 += (v - m) * (v - m);
  for (float v : p.levels[1].data) var1 += (v - m) * (v - m);
  var0 /= p.levels[0].data.size();
  var1 /= p.levels[1].data.size();
  EXPECT_NEAR(var0 / var1, 4.0, 0.1);

  const Pyramid no_grad = Pyramid::build(img, 2, false);
  EXPECT_EQ(no_grad.levels.size(), 2u);
  EXPECT_TRUE(no_grad.gx.empty());
}

TEST(Image, RebuildReusesStorageAndMatchesBuild) {
  Pyramid p = Pyramid::build(randomImage(640, 512, 5), 4);
  const float* level2 = p.levels[2].data.data();
  const float* gx1 = p.gx[1].data.data();
  const ImageF next = randomImage(640, 512, 6);
  p.rebuild(next, 4);
  EXPECT_EQ(p.levels[2].data.data(), level2);
  EXPECT_EQ(p.gx[1].data.data(), gx1);
  const Pyramid fresh = Pyramid::build(next, 4);
  ASSERT_EQ(p.levels.size(), fresh.levels.size());
  for (std::size_t l = 0; l < fresh.levels.size(); ++l) {
    EXPECT_EQ(p.levels[l].data, fresh.levels[l].data);
    EXPECT_EQ(p.gx[l].data, fresh.gx[l].data);
    EXPECT_EQ(p.gy[l].data, fresh.gy[l].data);
  }
  // Reused gradient buffers still get a zero border (stale values must not survive).
  ImageF gx(8, 6, 123.f), gy(8, 6, 123.f);
  gradients(ramp(8, 6, 1.f, 2.f, 0.f), gx, gy);
  EXPECT_EQ(gx.at(0, 3), 0.f);
  EXPECT_EQ(gx.at(7, 3), 0.f);
  EXPECT_EQ(gy.at(4, 0), 0.f);
  EXPECT_EQ(gy.at(4, 5), 0.f);
  EXPECT_FLOAT_EQ(gy.at(4, 3), 2.f);
  // Fewer levels than before shrinks the pyramid; no gradients clears them.
  p.rebuild(next, 2, false);
  EXPECT_EQ(p.levels.size(), 2u);
  EXPECT_TRUE(p.gx.empty());
}

TEST(Image, PyramidStopsBeforeEmptyLevels) {
  const Pyramid p = Pyramid::build(randomImage(5, 3, 3), 6);
  ASSERT_EQ(p.levels.size(), 2u);  // 5x3 -> 2x1, then nothing
  EXPECT_EQ(p.levels[1].width, 2);
  EXPECT_EQ(p.levels[1].height, 1);
  EXPECT_EQ(Pyramid::build(randomImage(8, 8, 4), 0).levels.size(), 1u);
}

TEST(Image, GradientsOfLinearRamp) {
  const ImageF img = ramp(64, 48, 3.f, -2.f, 7000.f);
  ImageF gx, gy;
  gradients(img, gx, gy);
  ASSERT_EQ(gx.width, 64);
  ASSERT_EQ(gy.height, 48);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const bool border = x == 0 || y == 0 || x == img.width - 1 || y == img.height - 1;
      ASSERT_NEAR(gx.at(x, y), border ? 0.f : 3.f, 1e-3) << x << "," << y;
      ASSERT_NEAR(gy.at(x, y), border ? 0.f : -2.f, 1e-3) << x << "," << y;
    }
  }
  // Pyramid gradients are per level pixel: twice the slope at each coarser level.
  const Pyramid p = Pyramid::build(ramp(640, 512, 0.5f, 0.25f, 100.f), 4);
  for (int l = 0; l < 4; ++l) {
    EXPECT_NEAR(p.gx[l].at(10, 10), 0.5f * float(1 << l), 1e-3) << l;
    EXPECT_NEAR(p.gy[l].at(10, 10), 0.25f * float(1 << l), 1e-3) << l;
  }
  // Tiny images: all zero, right size.
  const ImageF tiny = ramp(2, 2, 1.f, 1.f, 0.f);
  gradients(tiny, gx, gy);
  EXPECT_EQ(gx.data, std::vector<float>(4, 0.f));
}
