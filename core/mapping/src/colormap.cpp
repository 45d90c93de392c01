#include "thermomap/mapping/colormap.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace thermomap {
namespace {

struct Knot {
  double t, r, g, b;
};

// Piecewise-linear interpolation of knots (t ascending, first 0, last 1) into 256 entries.
ColormapTable fromKnots(const Knot* knots, std::size_t n) {
  ColormapTable table;
  std::size_t k = 0;
  for (int i = 0; i < 256; ++i) {
    const double t = i / 255.0;
    while (k + 2 < n && knots[k + 1].t < t) ++k;
    const Knot& a = knots[k];
    const Knot& b = knots[k + 1];
    const double u = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
    auto channel = [&](double x, double y) {
      return static_cast<uint8_t>(std::lround(std::clamp(x + u * (y - x), 0.0, 1.0) * 255.0));
    };
    table[i] = Rgb8{channel(a.r, b.r), channel(a.g, b.g), channel(a.b, b.b)};
  }
  return table;
}

// cmocean "balance" (Thyng et al. 2016, MIT licence): diverging, dark blue - white - dark red,
// perceptually near-uniform. Represented here by knots along its path, interpolated in RGB; within a
// few levels of the published table, which is enough for display and export colours.
ColormapTable makeBalance() {
  static const Knot k[] = {
      {0.00, 0.094, 0.108, 0.252}, {0.10, 0.118, 0.196, 0.478}, {0.20, 0.106, 0.318, 0.690},
      {0.30, 0.247, 0.494, 0.749}, {0.40, 0.588, 0.690, 0.824}, {0.50, 0.945, 0.941, 0.937},
      {0.60, 0.867, 0.647, 0.565}, {0.70, 0.780, 0.424, 0.333}, {0.80, 0.698, 0.212, 0.153},
      {0.90, 0.510, 0.071, 0.122}, {1.00, 0.236, 0.037, 0.060}};
  return fromKnots(k, sizeof(k) / sizeof(k[0]));
}

// "Iron" (ironbow), the thermography palette: black - indigo - purple - red - orange - yellow - white.
ColormapTable makeIron() {
  static const Knot k[] = {{0.00, 0.00, 0.00, 0.00}, {0.12, 0.12, 0.00, 0.42}, {0.28, 0.45, 0.00, 0.60},
                           {0.42, 0.72, 0.08, 0.50}, {0.56, 0.89, 0.30, 0.16}, {0.70, 0.98, 0.52, 0.02},
                           {0.85, 1.00, 0.80, 0.15}, {1.00, 1.00, 1.00, 0.95}};
  return fromKnots(k, sizeof(k) / sizeof(k[0]));
}

ColormapTable makeGrey() {
  ColormapTable table;
  for (int i = 0; i < 256; ++i) table[i] = Rgb8{uint8_t(i), uint8_t(i), uint8_t(i)};
  return table;
}

// Google's Turbo (Mikhailov 2019) from its published degree-5 polynomial fit.
ColormapTable makeTurbo() {
  static const double kr[6] = {0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943};
  static const double kg[6] = {0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604};
  static const double kb[6] = {0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973};
  auto poly = [](const double* c, double x) {
    double y = 0, p = 1;
    for (int i = 0; i < 6; ++i, p *= x) y += c[i] * p;
    return static_cast<uint8_t>(std::lround(std::clamp(y, 0.0, 1.0) * 255.0));
  };
  ColormapTable table;
  for (int i = 0; i < 256; ++i) {
    const double x = i / 255.0;
    table[i] = Rgb8{poly(kr, x), poly(kg, x), poly(kb, x)};
  }
  return table;
}

}  // namespace

const ColormapTable& colormapTable(Colormap cm) {
  static const ColormapTable balance = makeBalance();
  static const ColormapTable iron = makeIron();
  static const ColormapTable grey = makeGrey();
  static const ColormapTable turbo = makeTurbo();
  switch (cm) {
    case Colormap::Balance: return balance;
    case Colormap::Iron: return iron;
    case Colormap::Grey: return grey;
    case Colormap::Turbo: return turbo;
  }
  return balance;
}

std::optional<Colormap> colormapFromName(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "balance") return Colormap::Balance;
  if (lower == "iron" || lower == "ironbow") return Colormap::Iron;
  if (lower == "grey" || lower == "gray") return Colormap::Grey;
  if (lower == "turbo") return Colormap::Turbo;
  return std::nullopt;
}

const char* colormapName(Colormap cm) {
  switch (cm) {
    case Colormap::Balance: return "balance";
    case Colormap::Iron: return "iron";
    case Colormap::Grey: return "grey";
    case Colormap::Turbo: return "turbo";
  }
  return "balance";
}

std::vector<std::string> colormapNames() { return {"balance", "iron", "grey", "turbo"}; }

bool Isotherm::contains(double temp_k) const {
  switch (mode) {
    case IsothermMode::Off: return true;
    case IsothermMode::Above: return temp_k >= lo_k;
    case IsothermMode::Below: return temp_k <= hi_k;
    case IsothermMode::Between: return temp_k >= std::min(lo_k, hi_k) && temp_k <= std::max(lo_k, hi_k);
  }
  return true;
}

std::optional<IsothermMode> isothermModeFromName(std::string_view name) {
  std::string n(name);
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "off") return IsothermMode::Off;
  if (n == "above") return IsothermMode::Above;
  if (n == "below") return IsothermMode::Below;
  if (n == "between") return IsothermMode::Between;
  return std::nullopt;
}

const char* isothermModeName(IsothermMode mode) {
  switch (mode) {
    case IsothermMode::Off: return "off";
    case IsothermMode::Above: return "above";
    case IsothermMode::Below: return "below";
    case IsothermMode::Between: return "between";
  }
  return "off";
}

namespace {
// The grey drawn for a value outside the isotherm band: a dimmed ramp of its position in the range.
Rgb8 isothermGrey(double t) {
  const auto g = static_cast<uint8_t>(std::lround(40.0 + 150.0 * t));
  return Rgb8{g, g, g};
}
}  // namespace

ColorScale ColorScale::fixed(Colormap cm, double lo_k, double hi_k) {
  ColorScale s;
  s.colormap = cm;
  s.lo_k = lo_k;
  s.hi_k = hi_k;
  return s;
}

ColorScale ColorScale::fromQuantiles(Colormap cm, const float* temp_k, std::size_t n, double q_lo, double q_hi) {
  ColorScale s;
  s.colormap = cm;
  q_lo = std::clamp(q_lo, 0.0, 1.0);
  q_hi = std::clamp(q_hi, 0.0, 1.0);
  if (q_lo > q_hi) std::swap(q_lo, q_hi);
  constexpr std::size_t kMaxSamples = 1u << 20;
  const std::size_t stride = n > kMaxSamples ? (n + kMaxSamples - 1) / kMaxSamples : 1;
  std::vector<float> v;
  v.reserve(std::min(n, kMaxSamples) + 1);
  for (std::size_t i = 0; i < n; i += stride)
    if (std::isfinite(temp_k[i])) v.push_back(temp_k[i]);
  if (v.empty()) return s;  // default 0..30 C
  auto quantile = [&v](double q) {
    const std::size_t k = static_cast<std::size_t>(std::floor(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return double(v[k]);
  };
  double lo = quantile(q_lo), hi = quantile(q_hi);
  if (!(hi - lo > 1e-6)) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5;
    hi = mid + 0.5;
  }
  s.lo_k = lo;
  s.hi_k = hi;
  return s;
}

double ColorScale::normalised(double temp_k) const {
  if (!std::isfinite(temp_k)) return std::numeric_limits<double>::quiet_NaN();
  const double span = hi_k - lo_k;
  double t = span != 0.0 ? (temp_k - lo_k) / span : 0.5;
  t = std::clamp(t, 0.0, 1.0);
  if (steps && *steps >= 2) {
    const int n = *steps;
    const int band = std::min(n - 1, static_cast<int>(std::floor(t * n)));
    t = double(band) / double(n - 1);
  }
  return t;
}

Rgb8 ColorScale::map(double temp_k) const {
  const double t = normalised(temp_k);
  if (std::isnan(t)) return nan_color;
  if (!isotherm.contains(temp_k)) return isothermGrey(t);
  return colormapTable(colormap)[static_cast<std::size_t>(std::lround(t * 255.0))];
}

void ColorScale::map(const float* temp_k, std::size_t n, Rgb8* out) const {
  const ColormapTable& table = colormapTable(colormap);
  const bool stepped = steps && *steps >= 2;
  const double span = hi_k - lo_k;
  const float scale = span != 0.0 ? float(255.0 / span) : 0.f;
  const float lo = float(lo_k);
  for (std::size_t i = 0; i < n; ++i) {
    const float v = temp_k[i];
    if (!std::isfinite(v)) {
      out[i] = nan_color;
    } else if (stepped || isotherm.active()) {
      out[i] = map(double(v));
    } else {
      const float x = span != 0.0 ? std::clamp((v - lo) * scale, 0.f, 255.f) : 127.5f;
      out[i] = table[static_cast<std::size_t>(x + 0.5f)];
    }
  }
}

void ColorScale::mapCounts(const uint16_t* counts, std::size_t n, const Radiometry& radiometry, Rgb8* out) const {
  // In blocks so the kelvin scratch stays in cache for big images.
  constexpr std::size_t kBlock = 4096;
  float kelvin[kBlock];
  for (std::size_t i = 0; i < n; i += kBlock) {
    const std::size_t m = std::min(kBlock, n - i);
    radiometry.countsToKelvin(counts + i, kelvin, m);
    map(kelvin, m, out + i);
  }
}

std::vector<Rgb8> ColorScale::mapCounts(const std::vector<uint16_t>& counts, const Radiometry& radiometry) const {
  std::vector<Rgb8> out(counts.size());
  mapCounts(counts.data(), counts.size(), radiometry, out.data());
  return out;
}

}  // namespace thermomap
