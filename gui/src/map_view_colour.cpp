// MapView's side of the shared colour model: palette and range from the ColorScale the main window passes;
// the isotherm band travels with it (colorScale().isotherm) for the map's isotherm rendering.
#include "thermomap/gui/map_view.h"

namespace thermomap::gui {

void MapView::setColorScale(const ColorScale& scale, bool auto_range) {
  const bool palette_changed = !colour_scale_set_ || scale.colormap != colour_scale_.colormap;
  const std::optional<std::pair<double, double>> range =
      auto_range ? std::nullopt : std::optional(std::pair{scale.lo_k, scale.hi_k});
  const bool range_changed = !colour_scale_set_ || range != colour_range_;
  colour_scale_ = scale;
  colour_range_ = range;
  colour_scale_set_ = true;
  if (palette_changed) setColormap(scale.colormap);
  if (range_changed) setTemperatureRange(range);  // rebuilds the cloud's colours: only when it moved
}

}  // namespace thermomap::gui
