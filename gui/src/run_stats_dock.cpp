#include "thermomap/gui/run_stats_dock.h"

#include <cmath>

#include <QFormLayout>
#include <QLabel>
#include <QProgressBar>
#include <QVBoxLayout>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>

namespace thermomap::gui {

using namespace QtCharts;

namespace {
constexpr int kMaxPlotPoints = 3000;
const char* kFields[] = {"Status",         "Frames",    "Keyframes",  "Lost frames",  "LiDAR-carried frames",
                         "Scans",          "fps",       "ms per frame", "mean ms per frame", "Residual sigma",
                         "Inliers",        "Speed",     "Stream time",  "Dropped GUI frames"};
}  // namespace

RunStatsDock::RunStatsDock(QWidget* parent) : QDockWidget(tr("Run statistics"), parent) {
  setObjectName("RunStatsDock");
  auto* w = new QWidget(this);
  auto* layout = new QVBoxLayout(w);
  layout->setContentsMargins(4, 4, 4, 4);
  progress_ = new QProgressBar(w);
  progress_->setObjectName("RunProgress");
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  progress_->setFormat(tr("idle"));
  layout->addWidget(progress_);
  auto* form = new QFormLayout;
  form->setLabelAlignment(Qt::AlignRight);
  for (const char* f : kFields) {
    auto* label = new QLabel(QStringLiteral("-"), w);
    label->setTextInteractionFlags(Qt::TextSelectableByMouse);
    fields_.insert(QString::fromLatin1(f), label);
    form->addRow(QString::fromLatin1(f), label);
  }
  layout->addLayout(form);

  chart_ = new QChart;
  chart_->setTheme(QChart::ChartThemeDark);
  chart_->setBackgroundRoundness(0);
  chart_->setMargins(QMargins(2, 2, 2, 2));
  chart_->legend()->setAlignment(Qt::AlignBottom);
  residual_ = new QLineSeries(chart_);
  residual_->setName(tr("residual sigma (counts)"));
  speed_ = new QLineSeries(chart_);
  speed_->setName(tr("speed (m/s)"));
  chart_->addSeries(residual_);
  chart_->addSeries(speed_);
  axis_t_ = new QValueAxis(chart_);
  axis_t_->setTitleText(tr("s"));
  axis_t_->setLabelFormat("%.0f");
  axis_res_ = new QValueAxis(chart_);
  axis_res_->setLabelFormat("%.1f");
  axis_speed_ = new QValueAxis(chart_);
  axis_speed_->setLabelFormat("%.1f");
  chart_->addAxis(axis_t_, Qt::AlignBottom);
  chart_->addAxis(axis_res_, Qt::AlignLeft);
  chart_->addAxis(axis_speed_, Qt::AlignRight);
  residual_->attachAxis(axis_t_);
  residual_->attachAxis(axis_res_);
  speed_->attachAxis(axis_t_);
  speed_->attachAxis(axis_speed_);
  auto* view = new QChartView(chart_, w);
  view->setObjectName("RunPlot");
  view->setRenderHint(QPainter::Antialiasing);
  view->setMinimumHeight(180);
  layout->addWidget(view, 1);
  setWidget(w);
  reset();
}

QLabel* RunStatsDock::field(const QString& name) { return fields_.value(name); }

QString RunStatsDock::fieldText(const QString& name) const {
  const QLabel* l = fields_.value(name);
  return l ? l->text() : QString();
}

QString RunStatsDock::value(const QString& name) const {
  QLabel* l = fields_.value(name);
  return l ? l->text() : QString();
}

int RunStatsDock::plottedPoints() const { return residual_->count() + pending_res_.size(); }

void RunStatsDock::reset() {
  for (QLabel* l : fields_) l->setText(QStringLiteral("-"));
  residual_->clear();
  speed_->clear();
  pending_res_.clear();
  pending_speed_.clear();
  chart_clock_.invalidate();
  max_res_ = 1;
  max_speed_ = 0.5;
  axis_t_->setRange(0, 10);
  axis_res_->setRange(0, max_res_);
  axis_speed_->setRange(0, max_speed_);
  progress_->setValue(0);
  progress_->setFormat(tr("idle"));
}

void RunStatsDock::showStats(const RunStats& s, quint64 dropped) {
  field("Status")->setText(QString::fromStdString(s.status));
  field("Frames")->setText(s.total_frames ? QStringLiteral("%1 / %2").arg(s.frames).arg(s.total_frames)
                                          : QString::number(s.frames));
  field("Keyframes")->setText(QString::number(s.keyframes));
  field("Lost frames")->setText(QString::number(s.lost));
  field("LiDAR-carried frames")->setText(QString::number(s.lidar_only));
  field("Scans")->setText(QString::number(s.scans));
  field("fps")->setText(QString::number(s.fps, 'f', 1));
  field("ms per frame")->setText(QString::number(s.ms_per_frame, 'f', 1));
  field("mean ms per frame")->setText(QString::number(s.mean_ms_per_frame, 'f', 1));
  field("Residual sigma")->setText(QString::number(s.residual_sigma, 'f', 2));
  field("Inliers")->setText(QStringLiteral("%1 %").arg(s.inlier_ratio * 100, 0, 'f', 0));
  field("Speed")->setText(QStringLiteral("%1 m/s").arg(s.speed_mps, 0, 'f', 2));
  field("Stream time")->setText(QStringLiteral("%1 s").arg(s.stream_time_s, 0, 'f', 2));
  field("Dropped GUI frames")->setText(QString::number(dropped));
  progress_->setValue(int(s.progress * 1000));
  progress_->setFormat(QStringLiteral("%1 %").arg(s.progress * 100, 0, 'f', 0));

  // Every sample is kept, but the chart is redrawn about once a second: a Qt Charts update is a
  // QGraphicsScene pass plus a window composition (tens of ms with software OpenGL).
  pending_res_.append(QPointF(s.stream_time_s, s.residual_sigma));
  pending_speed_.append(QPointF(s.stream_time_s, std::min(s.speed_mps, 20.0)));
  max_res_ = std::max(max_res_, s.residual_sigma * 1.1);
  max_speed_ = std::max(max_speed_, std::min(s.speed_mps, 20.0) * 1.1);
  last_t_ = s.stream_time_s;
  if (!chart_clock_.isValid() || chart_clock_.elapsed() >= 1000) flushChart();
}

void RunStatsDock::flushChart() {
  chart_clock_.restart();
  if (pending_res_.isEmpty()) return;
  if (residual_->count() + pending_res_.size() >= kMaxPlotPoints) {
    residual_->removePoints(0, residual_->count() / 2);
    speed_->removePoints(0, speed_->count() / 2);
  }
  residual_->append(pending_res_);
  speed_->append(pending_speed_);
  pending_res_.clear();
  pending_speed_.clear();
  // Axis ranges move in steps (time in 10 s, values to 1-2-5 numbers): an axis change re-lays out its labels
  // and the chart, the costliest part of an update (30-70 ms on a loaded machine, bench_gui_stall).
  const double t0 = residual_->count() ? residual_->at(0).x() : 0;
  const double t1 = std::max(t0 + 10, std::ceil(last_t_ / 10.0) * 10.0);
  if (axis_t_->min() != t0 || axis_t_->max() != t1) axis_t_->setRange(t0, t1);
  auto nice = [](double v) {
    if (!(v > 0)) return 1.0;
    const double p = std::pow(10.0, std::floor(std::log10(v)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (v <= m * p) return m * p;
    return 10.0 * p;
  };
  const double res_hi = nice(max_res_), speed_hi = nice(max_speed_);
  if (axis_res_->max() != res_hi) axis_res_->setRange(0, res_hi);
  if (axis_speed_->max() != speed_hi) axis_speed_->setRange(0, speed_hi);
}

void RunStatsDock::showOutcome(const QString& text) {
  flushChart();
  progress_->setFormat(text);
}

}  // namespace thermomap::gui
