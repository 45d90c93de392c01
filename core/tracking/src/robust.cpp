#include "thermomap/tracking/robust.h"

#include <cmath>

namespace thermomap {

double estimateTScale(const float* r, std::size_t n, double nu, double initial_sigma, int max_iterations,
                      double tolerance) {
  if (n == 0) return 0.0;
  double s2 = initial_sigma * initial_sigma;
  if (!(s2 > 0)) {
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) acc += double(r[i]) * r[i];
    s2 = acc / double(n);
  }
  if (!(s2 > 0)) return 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    double acc = 0;
    const double inv = 1.0 / s2;
    for (std::size_t i = 0; i < n; ++i) {
      const double r2 = double(r[i]) * r[i];
      acc += r2 * (nu + 1.0) / (nu + r2 * inv);
    }
    const double next = acc / double(n);
    const bool done = std::abs(next - s2) <= tolerance * s2;
    s2 = next;
    if (done || !(s2 > 0)) break;
  }
  return std::sqrt(std::max(s2, 0.0));
}

}  // namespace thermomap
