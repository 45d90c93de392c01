#pragma once
// Temperature colormaps shared by the exporters and the GUI (no Qt here: the GUI wraps the RGB bytes
// in a QImage itself). A ColorScale keeps the colormap, the display range in kelvin, the colour for
// "no temperature" and an optional number of discrete steps as separate settings, as CloudCompare's
// scalar fields do; the default range comes from quantiles of the data (COLMAP's habit), never
// min/max, so a few hot pixels do not flatten the picture.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "thermomap/geometry/radiometry.h"

namespace thermomap {

enum class Colormap { Balance, Iron, Grey, Turbo };

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb8& a, const Rgb8& b) { return !(a == b); }
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 arrays are used as packed RGB888 buffers");

using ColormapTable = std::array<Rgb8, 256>;

// 256-entry table of a colormap (built once, thread-safe).
const ColormapTable& colormapTable(Colormap cm);
// "balance", "iron", "grey" (also "gray"), "turbo"; case-insensitive. nullopt when unknown.
std::optional<Colormap> colormapFromName(std::string_view name);
const char* colormapName(Colormap cm);
// Canonical names in a stable order (for CLI help and GUI combo boxes).
std::vector<std::string> colormapNames();

// FLIR-style isotherm / alarm colouring: values inside the band keep the palette's colour, the rest are drawn
// as a grey ramp of the same normalised position (so the scene stays readable). Above = [lo_k, inf),
// Below = (-inf, hi_k], Between = [lo_k, hi_k]. The thermal view and the map share it through ColorScale.
enum class IsothermMode { Off, Above, Below, Between };

struct Isotherm {
  IsothermMode mode = IsothermMode::Off;
  double lo_k = kZeroCelsiusK + 30.0;
  double hi_k = kZeroCelsiusK + 40.0;
  bool active() const { return mode != IsothermMode::Off; }
  // True when a finite value is inside the band (always true when Off).
  bool contains(double temp_k) const;
};
// "off", "above", "below", "between"; case-insensitive. nullopt when unknown.
std::optional<IsothermMode> isothermModeFromName(std::string_view name);
const char* isothermModeName(IsothermMode mode);

struct ColorScale {
  Colormap colormap = Colormap::Balance;
  double lo_k = kZeroCelsiusK + 0.0;   // value mapped to the first table entry
  double hi_k = kZeroCelsiusK + 30.0;  // value mapped to the last table entry
  Rgb8 nan_color{96, 96, 96};          // NaN / infinite / "no temperature"
  // Number of discrete colour bands; unset = continuous (256 levels). Values < 2 mean continuous.
  std::optional<int> steps;
  Isotherm isotherm;  // Off by default: every value in the palette

  static ColorScale fixed(Colormap cm, double lo_k, double hi_k);
  // Range from the [q_lo, q_hi] quantiles of the finite values (NaNs ignored). Large inputs are
  // subsampled (at most ~1M values) so this stays cheap on big maps. With no finite value, or a
  // degenerate range, falls back to a 1 K wide range around the value (or the 0..30 C default).
  static ColorScale fromQuantiles(Colormap cm, const float* temp_k, std::size_t n, double q_lo = 0.02,
                                  double q_hi = 0.98);

  // Position in [0, 1] of a temperature (clamped; NaN for non-finite input), after stepping.
  double normalised(double temp_k) const;
  Rgb8 map(double temp_k) const;
  // Vectorised: n kelvin values -> n colours.
  void map(const float* temp_k, std::size_t n, Rgb8* out) const;
  // Vectorised over a raw image: counts -> kelvin (with the camera's radiometry) -> colour.
  // `out` receives n colours, i.e. an RGB888 buffer of 3 * n bytes.
  void mapCounts(const uint16_t* counts, std::size_t n, const Radiometry& radiometry, Rgb8* out) const;
  std::vector<Rgb8> mapCounts(const std::vector<uint16_t>& counts, const Radiometry& radiometry) const;
};

}  // namespace thermomap
