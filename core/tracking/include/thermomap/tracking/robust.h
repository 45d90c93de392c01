#pragma once
// Robust weights for direct alignment: Student t-distribution (Kerl et al. 2013), as the paper uses.
#include <cstddef>

namespace thermomap {

// w(r) = (nu + 1) / (nu + (r / sigma)^2)
inline float tDistributionWeight(float r, float sigma, float nu) {
  const float x = r / sigma;
  return (nu + 1.f) / (nu + x * x);
}

// Scale of a t-distribution with known nu by the fixed-point iteration
//   sigma^2 = (1/n) sum_i r_i^2 (nu + 1) / (nu + r_i^2 / sigma^2),
// starting from `initial_sigma` (<= 0: from the RMS). The MLE of the scale for t-distributed residuals.
// Returns 0 for n == 0.
double estimateTScale(const float* r, std::size_t n, double nu, double initial_sigma = 0.0, int max_iterations = 30,
                      double tolerance = 1e-5);
// The same from squared residuals (the aligner's inner loop: squares once, float accumulation per pass).
double estimateTScaleSquared(const float* r2, std::size_t n, double nu, double initial_sigma = 0.0,
                             int max_iterations = 30, double tolerance = 1e-5);

}  // namespace thermomap
