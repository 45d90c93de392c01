// The main window's share of the inspection workspace: the pick dock, and the status bar lines for a pick, a
// two-point measure and the temperature under the cursor on the mesh.
#include <QDockWidget>
#include <QLabel>
#include <QStatusBar>

#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/pick_panel.h"

namespace thermomap::gui {

void MainWindow::buildInspection() {
  qRegisterMetaType<thermomap::gui::PickResult>("thermomap::gui::PickResult");
  auto* dock = new QDockWidget(tr("Pick"), this);
  dock->setObjectName("PickDock");
  pick_ = new PickPanel(dock);
  dock->setWidget(pick_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  connect(map_, &MapView::picked, this, [this](const PickResult& p) {
    pick_->showPick(p);
    statusBar()->showMessage(describePick(p), 15000);
  });
  connect(map_, &MapView::measured, this, [this](const PickResult& a, const PickResult& b) {
    pick_->showMeasure(a, b);
    statusBar()->showMessage(describeMeasure(a, b), 15000);
  });
  // The thermal view's cursor readout shares the permanent label; the mesh writes there while hovered.
  connect(map_, &MapView::hovered, this, [this](const PickResult& p) {
    if (p.hit) readout_->setText(tr("Mesh: %1").arg(describePick(p)));
  });
}

void MainWindow::inspectOutcome(const RunOutcomePtr& o) {
  map_->setPickCloud(o ? o->cloud : nullptr);
  pick_->setMapStore(o ? QString::fromStdString(o->map_store) : QString());
}

}  // namespace thermomap::gui
