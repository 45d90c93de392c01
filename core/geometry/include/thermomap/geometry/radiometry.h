#pragma once
// Counts <-> temperature for thermal cameras.
//  (a) Temperature-linear output (FLIR A65 / Tau2 TLinear): T_K = counts * kelvin_per_count + offset_k.
//  (b) Raw radiometric counts with Planck constants R1, B, F, O, R2, plus emissivity and reflected
//      apparent temperature, applied in raw (radiance) space:
//      S_obj = (S - (1 - e) * S_refl) / e,  S(T) = R1 / (R2 * (exp(B / T) - F)) - O,  T = B / ln(R1 / (R2 (S + O)) + F).
#include <cstdint>
#include <cstddef>

namespace thermomap {

struct PlanckConstants {
  double R1 = 0, B = 0, F = 1, O = 0, R2 = 1;
};

struct Radiometry {
  enum class Mode { TemperatureLinear, Planck };
  Mode mode = Mode::TemperatureLinear;
  double kelvin_per_count = 0.04;  // TLinear resolution: 0.04 (high) or 0.4 (low)
  double offset_k = 0.0;           // TLinear: T_K = counts * kelvin_per_count + offset_k
  PlanckConstants planck;
  double emissivity = 1.0;
  double reflected_temp_k = 293.15;

  // Planck mode: counts at or below the model's floor (S_obj + O <= 0) have no temperature: NaN.
  double countsToKelvin(double counts) const;
  double kelvinToCounts(double kelvin) const;
  // Local slope dT/dcount at a given count (constant in TLinear mode).
  double kelvinPerCountAt(double counts) const;
  // Vectorised over an image (n values). uint16 input goes through a look-up table over the
  // frame's count range (identical values to the scalar function). kelvinToCounts rounds to the
  // nearest count and clamps to [0, 65535] (NaN -> 0).
  void countsToKelvin(const uint16_t* counts, float* kelvin, std::size_t n) const;
  void countsToKelvin(const float* counts, float* kelvin, std::size_t n) const;
  void kelvinToCounts(const float* kelvin, uint16_t* counts, std::size_t n) const;
};

// Object parameters applied to apparent temperatures (a temperature-linear camera's output, or a Planck
// camera's with emissivity 1), as thermography software does: the surface's emissivity and the reflected
// apparent temperature. Radiance mixing in the LWIR band, with Planck's law at 10 um (B = c2 / 10 um):
//   S(T_app) = e S(T_obj) + (1 - e) S(T_refl),  S(T) = 1 / (exp(B / T) - 1).
struct ObjectParameters {
  double emissivity = 1.0;
  double reflected_temp_k = 293.15;
  bool active() const { return emissivity < 1.0; }
  // NaN when the apparent radiance is below the reflected part (emissivity too low for this reading).
  double objectKelvin(double apparent_k) const;
  double apparentKelvin(double object_k) const;
};

constexpr double kZeroCelsiusK = 273.15;

}  // namespace thermomap
