#pragma once
// A raw thermal frame composed for display (no widgets: workers call this). The thermal view owns the
// settings; the engine bridge keeps a copy so a live frame's image is composed off the GUI thread.
#include <QImage>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/gui/session_source.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

enum class RangeMode { Auto, Locked, Fixed };

// Everything that decides how a raw frame becomes the displayed image. The view owns one; the engine
// bridge keeps a copy so a worker composes the image of a live frame (the GUI thread only paints it).
struct ThermalDisplaySettings {
  Radiometry radiometry;
  Colormap colormap = Colormap::Iron;
  RangeMode range_mode = RangeMode::Auto;
  double fixed_lo_c = 0, fixed_hi_c = 40;
  double q_lo = 0.02, q_hi = 0.98;
  double locked_lo_k = kZeroCelsiusK, locked_hi_k = kZeroCelsiusK + 30;  // RangeMode::Locked
  bool overlay_visible = true;
  int point_size = 2;
  double opacity = 0.85;
  std::optional<std::pair<float, float>> fixed_depth_m;
  Isotherm isotherm;  // Off: every value in the palette
  std::uint64_t generation = 0;  // bumped by every change, so a stale composition is recognised
};

// A frame composed for display: kelvin per pixel, palette image with the LiDAR overlay blended in.
struct ThermalImage {
  ThermalFramePtr frame;
  std::vector<OverlayPoint> overlay;
  std::shared_ptr<const std::vector<float>> kelvin;
  double lo_k = 0, hi_k = 1;                    // palette range used
  std::pair<float, float> depth_range{0.5f, 30.f};  // overlay colour range used
  QImage composed;                              // RGB32, image resolution
  std::uint64_t generation = 0;                 // of the settings it was composed with
};
using ThermalImagePtr = std::shared_ptr<const ThermalImage>;

// Pure and thread-safe: counts -> kelvin -> range -> palette -> overlay (far points first).
ThermalImagePtr composeThermalImage(ThermalFramePtr frame, std::vector<OverlayPoint> overlay,
                                    const ThermalDisplaySettings& settings);
// Overlay colour of a depth within a depth range (turbo palette).
QRgb overlayColorFor(float depth_m, std::pair<float, float> depth_range);

}  // namespace thermomap::gui
