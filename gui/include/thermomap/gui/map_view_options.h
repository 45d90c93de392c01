#pragma once
// Command-line settings of the map view (`thermomap --map-camera ... --isotherm ...`, for screenshots and
// scripted inspections): parsed here so the application's main() stays a list of options.
#include <QString>
#include <optional>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

class MapView;

// "above:LO", "below:HI", "between:LO:HI" (degrees Celsius) or "off". nullopt and *error set when malformed.
std::optional<Isotherm> parseIsothermSpec(const QString& spec, QString* error);

// "top", "front", "side", "fit", "follow" or "keyframe:N[:BACK_M[:YAW_DEG]]" (from behind keyframe N, BACK_M metres back,
// looking YAW_DEG to the right of its optical axis). false and *error set when malformed or N is not a keyframe.
bool applyMapCameraSpec(MapView* view, const QString& spec, const std::vector<SE3>& keyframes, QString* error);

}  // namespace thermomap::gui
