// The main window's inspection part: the Anomalies dock next to the map, flying the map to the selected region,
// and File > Export report.
#include <QAction>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QStatusBar>

#include "thermomap/gui/anomalies_dock.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/run_stats_dock.h"

namespace thermomap::gui {

void MainWindow::buildAnomalies() {
  anomalies_ = new AnomaliesDock(this);
  addDockWidget(Qt::RightDockWidgetArea, anomalies_);
  if (stats_) tabifyDockWidget(stats_, anomalies_);
  connect(anomalies_, &AnomaliesDock::regionSelected, this,
          [this](const Eigen::Vector3d& c, const Eigen::Vector3d& n, double radius, const std::vector<Eigen::Vector3d>& outline) {
            map_->setHighlight(outline);
            if (outline.empty()) return;
            actions_.followCamera->setChecked(false);
            map_->focusOn(c, n, radius);
          });
  connect(anomalies_, &AnomaliesDock::detected, this, [this](bool ok, const QString& msg) {
    if (ok) log_->appendInfo(tr("anomalies: %1").arg(msg));
    else if (msg != tr("cancelled")) log_->appendWarning(tr("anomalies: %1").arg(msg));
  });
  connect(anomalies_, &AnomaliesDock::reportWritten, this, [this](const QString& path, bool ok, const QString& msg) {
    if (ok) {
      log_->appendInfo(tr("report written: %1").arg(path));
      statusBar()->showMessage(tr("Report written: %1").arg(path), 8000);
    } else {
      log_->appendWarning(tr("report %1: %2").arg(path, msg));
      if (!property("quietErrors").toBool()) QMessageBox::warning(this, tr("Export report"), msg);
    }
  });
  connect(actions_.exportReport, &QAction::triggered, this, &MainWindow::chooseReport);
  // The dock inspects the opened map; a run in the window replaces it (its map has no store).
  connect(map_document_, &MapDocument::opened, this, [this](const LoadedMapPtr& m) {
    anomalies_->setMapStore(QString::fromStdString(m->path));
    actions_.exportReport->setEnabled(true);
  });
  connect(run_, &RunController::started, this, [this] {
    anomalies_->setMapStore({});
    map_->setHighlight({});
    actions_.exportReport->setEnabled(false);
  });
}

void MainWindow::chooseReport() {
  if (anomalies_->mapStore().isEmpty()) return;
  const QString dir = QFileInfo(anomalies_->mapStore()).absolutePath();
  const QString path = QFileDialog::getSaveFileName(this, tr("Export survey report"), dir + "/survey.pdf",
                                                    tr("PDF report (*.pdf);;HTML report, images embedded (*.html)"));
  if (path.isEmpty()) return;
  anomalies_->show();
  anomalies_->raise();
  anomalies_->exportReport(path);
}

}  // namespace thermomap::gui
