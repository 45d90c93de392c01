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
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/inspect/tool_patch.h"

#include <algorithm>
#include <cmath>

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
  connect(thermalView(), &ThermalView::toolOnMapRequested, this, &MainWindow::showToolOnMap);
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

void MainWindow::showToolOnMap(int tool_id) {
  tool_patch_.clear();
  const ViewTool* tool = thermalView()->tool(tool_id);
  const auto& src = playback_->source();
  auto refuse = [this](const QString& why) {
    map_->setHighlight({});
    log_->appendWarning(tr("Show on map: %1").arg(why));
    statusBar()->showMessage(tr("Show on map: %1").arg(why), 10000);
  };
  if (!tool) return refuse(tr("no tool selected"));
  if (!export_outcome_ || !export_outcome_->cloud || export_outcome_->cloud->empty() || export_outcome_->trajectory.empty())
    return refuse(tr("no map: run SLAM on the session or open its map.tmdb, then play to the frame"));
  if (!src || !src->calibration() || shown_stamp_ns_ < 0)
    return refuse(tr("no calibrated frame of a session is shown (open the session the map was made from and play to a frame)"));
  // The frame's pose: the map trajectory's pose nearest in time (the map's own estimate of where the camera was).
  const auto& traj = export_outcome_->trajectory;
  const auto it = std::min_element(traj.begin(), traj.end(), [this](const TimedPose& a, const TimedPose& b) {
    return std::llabs(a.stamp_ns - shown_stamp_ns_) < std::llabs(b.stamp_ns - shown_stamp_ns_);
  });
  if (std::llabs(it->stamp_ns - shown_stamp_ns_) > 20'000'000)
    return refuse(tr("the frame at %1 s is not in the map's trajectory (another session's map?)").arg(shown_stamp_ns_ * 1e-9, 0, 'f', 3));
  const auto patch = inspect::pointsSeenByTool(export_outcome_->cloud->xyz, it->T_world_cam, src->calibration()->camera, tool->tool);
  if (patch.empty()) return refuse(tr("%1 covers no map point seen from this frame").arg(tool->name));
  // Each point as a small green cross (the highlight layer draws segments), and the camera on the patch.
  std::vector<Eigen::Vector3d> segs;
  segs.reserve(patch.size() * 6);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : patch) {
    const Eigen::Vector3d x = p.xyz.cast<double>();
    tool_patch_.push_back(p.xyz);
    c += x;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = 0.02 * Eigen::Vector3d::Unit(a);
      segs.push_back(x - e);
      segs.push_back(x + e);
    }
  }
  c /= double(patch.size());
  double radius = 0;
  for (const auto& p : patch) radius = std::max(radius, (p.xyz.cast<double>() - c).norm());
  map_->setHighlight(segs);
  actions_.followCamera->setChecked(false);
  map_->focusOn(c, it->T_world_cam.translation() - c, std::max(0.3, radius));
  statusBar()->showMessage(tr("%1 on the map: %2 points seen from this frame").arg(tool->name).arg(patch.size()), 10000);
}

}  // namespace thermomap::gui
