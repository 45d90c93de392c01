#pragma once
// Run statistics (fps, ms per frame, frames, keyframes, lost, tracking state, dropped GUI frames) and a
// small Qt Charts plot of the tracking residual and the camera speed over stream time.
#include <QDockWidget>
#include <QElapsedTimer>
#include <QList>
#include <QPointF>
#include <QMap>

#include "thermomap/gui/engine_bridge.h"

class QLabel;
class QProgressBar;
namespace QtCharts {
class QChart;
class QChartView;
class QLineSeries;
class QValueAxis;
}  // namespace QtCharts

namespace thermomap::gui {

class RunStatsDock : public QDockWidget {
  Q_OBJECT
 public:
  explicit RunStatsDock(QWidget* parent = nullptr);

  QString value(const QString& field) const;  // for tests: the displayed text of a field
  int plottedPoints() const;
  QProgressBar* progressBar() const { return progress_; }
  // The text shown for one statistic ("Lost frames", "LiDAR-carried frames", ...); empty if there is none.
  QString fieldText(const QString& name) const;

 public slots:
  void reset();
  void showStats(const thermomap::gui::RunStats& stats, quint64 dropped_frames);
  void showOutcome(const QString& text);

 private:
  void flushChart();
  QList<QPointF> pending_res_, pending_speed_;
  QElapsedTimer chart_clock_;
  double last_t_ = 0;
  QLabel* field(const QString& name);
  QMap<QString, QLabel*> fields_;
  QProgressBar* progress_;
  QtCharts::QChart* chart_;
  QtCharts::QLineSeries* residual_;
  QtCharts::QLineSeries* speed_;
  QtCharts::QValueAxis* axis_t_;
  QtCharts::QValueAxis* axis_res_;
  QtCharts::QValueAxis* axis_speed_;
  double max_res_ = 1, max_speed_ = 0.5;
};

}  // namespace thermomap::gui
