#pragma once
// A thermal frame prepared for tracking: raw counts as float (never rescaled) in a 2x2-mean pyramid.
#include <cstdint>

#include "thermomap/geometry/image.h"
#include "thermomap/io/types.h"
#include "thermomap/tracking/fixed_pattern.h"

namespace thermomap {

struct TrackingFrame {
  std::int64_t stamp_ns = 0;
  std::uint64_t index = 0;
  ThermalFramePtr raw;  // the frame as delivered (kept for keyframes, the map and loop closing)
  Pyramid pyramid;      // levels always; gradients only once the frame becomes a keyframe

  static TrackingFrame build(const ThermalFramePtr& frame, int levels);
  // The same into this frame's existing storage (the tracker's per-frame path: no allocation once warm).
  // With `fpn`, the fixed-pattern estimate is subtracted before the pyramid is built (after adding this frame
  // to the estimate when `update_fpn`).
  void assign(const ThermalFramePtr& frame, int levels, FixedPatternEstimator* fpn = nullptr,
              bool update_fpn = false);
  void ensureGradients();
  bool hasGradients() const { return pyramid.gx.size() == pyramid.levels.size(); }
};

// Mean absolute count difference between two frames over a sparse grid (every `step`-th pixel in x and y).
// A frozen (NUC/shutter) frame repeats the previous image exactly, so this is 0 for it, while sensor noise
// keeps it well above 0 for live frames.
double meanAbsFrameDifference(const ThermalFrame& a, const ThermalFrame& b, int step = 4);

}  // namespace thermomap
