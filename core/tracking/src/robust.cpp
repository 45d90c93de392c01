#include "thermomap/tracking/robust.h"

#include <algorithm>

#include <cmath>
#include <vector>

namespace thermomap {

double estimateTScale(const float* r, std::size_t n, double nu, double initial_sigma, int max_iterations,
                      double tolerance) {
  std::vector<float> r2(n);
  for (std::size_t i = 0; i < n; ++i) r2[i] = r[i] * r[i];
  return estimateTScaleSquared(r2.data(), n, nu, initial_sigma, max_iterations, tolerance);
}

double estimateTScaleSquared(const float* r2, std::size_t n, double nu, double initial_sigma, int max_iterations,
                             double tolerance) {
  if (n == 0) return 0.0;
  double s2 = initial_sigma * initial_sigma;
  if (!(s2 > 0)) {
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) acc += r2[i];
    s2 = acc / double(n);
  }
  if (!(s2 > 0)) return 0.0;
  const float nu1 = float(nu + 1.0), fnu = float(nu);
  for (int it = 0; it < max_iterations; ++it) {
    const float inv = float(1.0 / s2);
    // Blocks of float partial sums (vectorisable), summed in double.
    double acc = 0;
    std::size_t i = 0;
    constexpr std::size_t kBlock = 256;
    while (i < n) {
      const std::size_t e = std::min(n, i + kBlock);
      float part = 0.f;
      for (std::size_t j = i; j < e; ++j) part += r2[j] * nu1 / (fnu + r2[j] * inv);
      acc += part;
      i = e;
    }
    const double next = acc / double(n);
    const bool done = std::abs(next - s2) <= tolerance * s2;
    s2 = next;
    if (done || !(s2 > 0)) break;
  }
  return std::sqrt(std::max(s2, 0.0));
}

}  // namespace thermomap
