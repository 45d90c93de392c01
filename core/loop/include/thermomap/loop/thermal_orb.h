#pragma once
// ORB features on a raw thermal frame, as the paper does: counts -> temperature (Radiometry) -> 8 bit by a
// linear map of a FIXED temperature range (0..30 C by default), so the same surface gives the same grey
// level in every frame (no per-frame stretch that would change with what else is in view).
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/io/types.h"
#include "thermomap/loop/binary_descriptor.h"

namespace thermomap {

struct ThermalOrbParams {
  double min_celsius = 0.0;      // maps to grey 0
  double max_celsius = 30.0;     // maps to grey 255
  int max_features = 500;
  double scale_factor = 1.2;
  int levels = 8;
  int edge_threshold = 19;
  int fast_threshold = 7;        // thermal images have low contrast: lower than OpenCV's 20
};

struct ThermalFeatures {
  std::vector<float> x, y;       // keypoint pixels (level 0)
  std::vector<BinaryDescriptor> descriptors;
};

// Throws InputError when the range is empty or the frame is empty.
std::vector<std::uint8_t> thermalTo8bit(const ThermalFrame& frame, const Radiometry& radiometry,
                                        double min_celsius, double max_celsius);
ThermalFeatures extractThermalOrb(const ThermalFrame& frame, const Radiometry& radiometry,
                                  const ThermalOrbParams& params = {});

}  // namespace thermomap
