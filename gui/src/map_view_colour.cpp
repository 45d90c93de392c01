// MapView's side of the shared colour model: palette and range from the ColorScale the main window passes;
// the isotherm band travels with it and is drawn on the cloud, the mesh and the scalar bar (setIsotherm).
#include "thermomap/gui/map_view.h"

namespace thermomap::gui {

void MapView::setColorScale(const ColorScale& scale, bool auto_range) {
  const bool palette_changed = !colour_scale_set_ || scale.colormap != colour_scale_.colormap;
  const std::optional<std::pair<double, double>> range =
      auto_range ? std::nullopt : std::optional(std::pair{scale.lo_k, scale.hi_k});
  const bool range_changed = !colour_scale_set_ || range != colour_range_;
  const Isotherm& was = colour_scale_.isotherm;
  const bool iso_changed = !colour_scale_set_ || scale.isotherm.mode != was.mode || scale.isotherm.lo_k != was.lo_k ||
                           scale.isotherm.hi_k != was.hi_k;
  colour_scale_ = scale;
  colour_range_ = range;
  colour_scale_set_ = true;
  if (palette_changed) setColormap(scale.colormap);
  if (range_changed) setTemperatureRange(range);  // rebuilds the cloud's colours: only when it moved
  if (iso_changed) setIsotherm(scale.isotherm);    // the thermal panel's isotherm, drawn on the cloud and mesh
}

}  // namespace thermomap::gui
