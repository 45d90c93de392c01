// The one colour model of both views: the thermal panel owns it (its palette, range and isotherm controls
// write it); here its scale goes to the map view on every change.
#include "thermomap/gui/colour_scale_model.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

void MainWindow::connectColourScale() {
  ColourScaleModel* model = thermal_->colourModel();
  auto push = [this, model] {
    const ThermalView* v = thermal_->view();
    map_->setColorScale(model->scale({v->scale().lo_k, v->scale().hi_k}), !model->fixedRangeK());
  };
  connect(model, &ColourScaleModel::changed, this, push);
  push();
}

}  // namespace thermomap::gui
