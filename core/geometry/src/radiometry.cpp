#include "thermomap/geometry/radiometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace thermomap {

namespace {

// Constants of T(S) and S(T) folded once per call:
//   S_obj = S * inv_e - refl_term,  T = B / ln(R1/R2 / (S_obj + O) + F)
//   S     = e * (R1/R2 / (exp(B/T) - F) - O) + (1 - e) * S_refl
struct PlanckFold {
  double B, F, O, R1_R2, inv_e, refl_term, e, refl_raw_part;
};

double planckRaw(const PlanckConstants& p, double kelvin) {
  return p.R1 / (p.R2 * (std::exp(p.B / kelvin) - p.F)) - p.O;
}

PlanckFold fold(const Radiometry& r) {
  PlanckFold f;
  const PlanckConstants& p = r.planck;
  f.B = p.B;
  f.F = p.F;
  f.O = p.O;
  f.R1_R2 = p.R1 / p.R2;
  f.e = r.emissivity;
  f.inv_e = 1.0 / r.emissivity;
  const double s_refl = planckRaw(p, r.reflected_temp_k);
  f.refl_raw_part = (1.0 - r.emissivity) * s_refl;
  f.refl_term = f.refl_raw_part * f.inv_e;
  return f;
}

inline double planckToKelvin(const PlanckFold& f, double counts) {
  const double x = counts * f.inv_e - f.refl_term + f.O;  // S_obj + O
  const double arg = f.R1_R2 / x + f.F;
  if (!(x > 0.0) || !(arg > 1.0)) return std::numeric_limits<double>::quiet_NaN();
  return f.B / std::log(arg);
}

inline double planckToCounts(const PlanckFold& f, double kelvin) {
  const double s_obj = f.R1_R2 / (std::exp(f.B / kelvin) - f.F) - f.O;
  return f.e * s_obj + f.refl_raw_part;
}

inline uint16_t roundToCount(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 65535.0) return 65535;
  return uint16_t(c + 0.5);
}

}  // namespace

double Radiometry::countsToKelvin(double counts) const {
  if (mode == Mode::TemperatureLinear) return counts * kelvin_per_count + offset_k;
  return planckToKelvin(fold(*this), counts);
}

double Radiometry::kelvinToCounts(double kelvin) const {
  if (mode == Mode::TemperatureLinear) return (kelvin - offset_k) / kelvin_per_count;
  return planckToCounts(fold(*this), kelvin);
}

double Radiometry::kelvinPerCountAt(double counts) const {
  if (mode == Mode::TemperatureLinear) return kelvin_per_count;
  // T = B / L, L = ln(u), u = R1/R2 / x + F, x = S / e - refl_term + O:
  // dT/dS = B / L^2 * (1/u) * (R1/R2) / x^2 * (1/e)
  const PlanckFold f = fold(*this);
  const double x = counts * f.inv_e - f.refl_term + f.O;
  const double u = f.R1_R2 / x + f.F;
  if (!(x > 0.0) || !(u > 1.0)) return std::numeric_limits<double>::quiet_NaN();
  const double L = std::log(u);
  return f.B / (L * L) / u * f.R1_R2 / (x * x) * f.inv_e;
}

void Radiometry::countsToKelvin(const uint16_t* counts, float* kelvin, std::size_t n) const {
  if (n == 0) return;
  if (mode == Mode::TemperatureLinear) {
    const float k = float(kelvin_per_count), o = float(offset_k);
    for (std::size_t i = 0; i < n; ++i) kelvin[i] = float(counts[i]) * k + o;
    return;
  }
  // Raw thermal frames span a few hundred counts: a table over [min, max] replaces a log per pixel.
  uint16_t lo = 65535, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lo = std::min(lo, counts[i]);
    hi = std::max(hi, counts[i]);
  }
  const std::size_t range = std::size_t(hi) - lo + 1;
  const PlanckFold f = fold(*this);
  if (range > n) {
    for (std::size_t i = 0; i < n; ++i) kelvin[i] = float(planckToKelvin(f, counts[i]));
    return;
  }
  std::vector<float> lut(range);
  for (std::size_t c = 0; c < range; ++c) lut[c] = float(planckToKelvin(f, double(lo + c)));
  const float* table = lut.data();
  for (std::size_t i = 0; i < n; ++i) kelvin[i] = table[counts[i] - lo];
}

void Radiometry::countsToKelvin(const float* counts, float* kelvin, std::size_t n) const {
  if (mode == Mode::TemperatureLinear) {
    const float k = float(kelvin_per_count), o = float(offset_k);
    for (std::size_t i = 0; i < n; ++i) kelvin[i] = counts[i] * k + o;
    return;
  }
  const PlanckFold f = fold(*this);
  for (std::size_t i = 0; i < n; ++i) kelvin[i] = float(planckToKelvin(f, counts[i]));
}

void Radiometry::kelvinToCounts(const float* kelvin, uint16_t* counts, std::size_t n) const {
  if (mode == Mode::TemperatureLinear) {
    const double inv = 1.0 / kelvin_per_count;
    for (std::size_t i = 0; i < n; ++i) counts[i] = roundToCount((kelvin[i] - offset_k) * inv);
    return;
  }
  const PlanckFold f = fold(*this);
  for (std::size_t i = 0; i < n; ++i) counts[i] = roundToCount(planckToCounts(f, kelvin[i]));
}

namespace {
constexpr double kBandB = 14387.77 / 10.0;  // c2 / 10 um, kelvin
inline double bandRadiance(double k) { return 1.0 / (std::exp(kBandB / k) - 1.0); }
}  // namespace

double ObjectParameters::objectKelvin(double apparent_k) const {
  if (!active()) return apparent_k;
  const double s = (bandRadiance(apparent_k) - (1.0 - emissivity) * bandRadiance(reflected_temp_k)) / emissivity;
  if (!(s > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return kBandB / std::log1p(1.0 / s);
}

double ObjectParameters::apparentKelvin(double object_k) const {
  if (!active()) return object_k;
  const double s = emissivity * bandRadiance(object_k) + (1.0 - emissivity) * bandRadiance(reflected_temp_k);
  return kBandB / std::log1p(1.0 / s);
}

}  // namespace thermomap
