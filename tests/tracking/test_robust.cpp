// t-distribution weights and the scale estimate against known distributions.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "thermomap/tracking/robust.h"

using namespace thermomap;

TEST(TDistribution, WeightShape) {
  const float nu = 5.f;
  EXPECT_FLOAT_EQ(tDistributionWeight(0.f, 2.f, nu), 6.f / 5.f);
  EXPECT_FLOAT_EQ(tDistributionWeight(2.f, 2.f, nu), 1.f);
  EXPECT_FLOAT_EQ(tDistributionWeight(-3.f, 2.f, nu), tDistributionWeight(3.f, 2.f, nu));
  EXPECT_LT(tDistributionWeight(20.f, 2.f, nu), 0.06f);
  float prev = 10.f;
  for (float r = 0; r < 30; r += 0.5f) {
    const float w = tDistributionWeight(r, 2.f, nu);
    EXPECT_LT(w, prev + 1e-7f);
    prev = w;
  }
}

TEST(TDistribution, ScaleOfTSamplesIsRecovered) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0, 1);
  std::chi_squared_distribution<double> chi(5.0);
  for (double scale : {0.5, 3.0, 40.0}) {
    std::vector<float> r(200000);
    for (auto& x : r) x = float(scale * n01(rng) / std::sqrt(chi(rng) / 5.0));
    EXPECT_NEAR(estimateTScale(r.data(), r.size(), 5.0), scale, 0.02 * scale) << scale;
  }
}

TEST(TDistribution, ScaleIgnoresGrossOutliers) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0, 1);
  std::chi_squared_distribution<double> chi(5.0);
  std::vector<float> r(100000);
  for (auto& x : r) x = float(2.0 * n01(rng) / std::sqrt(chi(rng) / 5.0));
  double rms_clean = 0;
  for (float x : r) rms_clean += double(x) * x;
  const double s_clean = estimateTScale(r.data(), r.size(), 5.0);
  for (std::size_t i = 0; i < r.size(); i += 20) r[i] = 500.f;  // 5 % gross outliers
  const double s_dirty = estimateTScale(r.data(), r.size(), 5.0);
  double rms_dirty = 0;
  for (float x : r) rms_dirty += double(x) * x;
  EXPECT_GT(std::sqrt(rms_dirty / rms_clean), 10.0);  // the RMS explodes...
  // ...the t scale grows only by the weight cap of the outliers: s^2 ~ (0.95 s0^2) / (1 - 0.05 (nu + 1)).
  EXPECT_LT(s_dirty / s_clean, 1.4);
}

TEST(TDistribution, GaussianSamplesGiveTheKnownFixedPoint) {
  // For N(0, s^2) data the t(nu=5) fixed point satisfies E[r^2 (nu+1)/(nu + r^2/sigma^2)] = sigma^2;
  // numerically sigma ~= 0.915 s (solved once by quadrature); the estimate must match that, not s.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 4.0);
  std::vector<float> r(400000);
  for (auto& x : r) x = float(n(rng));
  const double s = estimateTScale(r.data(), r.size(), 5.0);
  // Quadrature of the fixed point for the check.
  double sigma = 4.0;
  for (int it = 0; it < 200; ++it) {
    double acc = 0, wsum = 0;
    for (int i = -4000; i <= 4000; ++i) {
      const double x = i * 0.005 * 4.0, pdf = std::exp(-0.5 * (x / 4.0) * (x / 4.0));
      acc += pdf * x * x * 6.0 / (5.0 + x * x / (sigma * sigma));
      wsum += pdf;
    }
    sigma = std::sqrt(acc / wsum);
  }
  EXPECT_LT(sigma, 3.9);
  EXPECT_NEAR(s, sigma, 0.01 * sigma);
}

TEST(TDistribution, EmptyInput) { EXPECT_EQ(estimateTScale(nullptr, 0, 5.0), 0.0); }

// The aligner's entry point (squared residuals) gives the same scale, and float partial sums keep it accurate
// on 20000 t-distributed residuals with gross outliers.
TEST(TDistribution, SquaredResidualEntryPointAgreesWithOutliers) {
  std::mt19937 rng(11);
  std::student_t_distribution<float> t(5.0f);
  std::vector<float> r(20000), r2(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = 3.5f * t(rng) + (i % 97 == 0 ? 400.f : 0.f);  // with gross outliers
    r2[i] = r[i] * r[i];
  }
  for (double init : {0.0, 1.0, 10.0}) {
    const double a = estimateTScale(r.data(), r.size(), 5.0, init), b = estimateTScaleSquared(r2.data(), r2.size(), 5.0, init);
    EXPECT_NEAR(b, a, 1e-4 * a) << init;
    EXPECT_NEAR(a, 3.5, 0.15);
  }
  EXPECT_EQ(estimateTScaleSquared(nullptr, 0, 5.0), 0.0);
}
