#include "thermomap/gui/anomalies_dock.h"

#include <QAction>
#include <QCheckBox>
#include <QCoreApplication>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent>
#include <cmath>
#include <exception>

#include "thermomap/engine/inspect_params.h"
#include "thermomap/engine/inspection.h"
#include "thermomap/geometry/radiometry.h"
#include "thermomap/report/survey_data.h"
#include "thermomap/report/survey_report.h"

namespace thermomap::gui {

namespace {

enum Column { kId, kClass, kSurface, kDelta, kArea, kTmax, kViews, kStatus, kNote, kColumns };

// A number that sorts as a number.
QTableWidgetItem* numberItem(double v, int decimals) {
  auto* it = new QTableWidgetItem;
  it->setData(Qt::DisplayRole, decimals > 0 ? QVariant(std::round(v * std::pow(10, decimals)) / std::pow(10, decimals))
                                            : QVariant(int(std::lround(v))));
  it->setFlags(it->flags() & ~Qt::ItemIsEditable);
  return it;
}

QTableWidgetItem* textItem(const QString& s, bool editable = false) {
  auto* it = new QTableWidgetItem(s);
  if (!editable) it->setFlags(it->flags() & ~Qt::ItemIsEditable);
  return it;
}

inspect::InspectParams registryDefaults() {
  ParameterRegistry reg;
  declareInspectParameters(reg);
  return inspectParamsFrom(reg);
}

}  // namespace

AnomaliesDock::AnomaliesDock(QWidget* parent) : QDockWidget(tr("Anomalies"), parent) {
  setObjectName("AnomaliesDock");
  auto* w = new QWidget(this);
  auto* v = new QVBoxLayout(w);
  const inspect::InspectParams defaults = registryDefaults();

  auto* form = new QFormLayout;
  delta_ = new QDoubleSpinBox(w);
  delta_->setObjectName("AnomalyThreshold");
  delta_->setRange(0.1, 50.0);
  delta_->setDecimals(2);
  delta_->setSingleStep(0.1);
  delta_->setSuffix(" K");
  delta_->setValue(defaults.delta_k);
  delta_->setToolTip(tr("|dT| against the background of the same surface (inspect.delta_k)"));
  area_ = new QDoubleSpinBox(w);
  area_->setObjectName("AnomalyMinArea");
  area_->setRange(0.001, 10.0);
  area_->setDecimals(3);
  area_->setSingleStep(0.01);
  area_->setSuffix(" m²");
  area_->setValue(defaults.min_area_m2);
  area_->setToolTip(tr("Smaller regions are dropped (inspect.min_area_m2)"));
  form->addRow(tr("Threshold"), delta_);
  form->addRow(tr("Minimum area"), area_);
  v->addLayout(form);

  auto* run = new QHBoxLayout;
  detect_ = new QPushButton(tr("Detect"), w);
  detect_->setObjectName("DetectAnomalies");
  cancel_ = new QPushButton(tr("Cancel"), w);
  cancel_->setEnabled(false);
  progress_ = new QProgressBar(w);
  progress_->setRange(0, 100);
  progress_->setVisible(false);
  run->addWidget(detect_);
  run->addWidget(cancel_);
  run->addWidget(progress_, 1);
  v->addLayout(run);
  status_ = new QLabel(w);
  status_->setObjectName("AnomalyStatus");
  status_->setWordWrap(true);
  v->addWidget(status_);

  table_ = new QTableWidget(0, kColumns, w);
  table_->setObjectName("AnomalyTable");
  table_->setHorizontalHeaderLabels({tr("No."), tr("Class"), tr("Surface"), tr("ΔT peak (K)"), tr("Area (m²)"),
                                     tr("T max (°C)"), tr("Views"), tr("Status"), tr("Note")});
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setSortingEnabled(true);
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
  table_->setMinimumHeight(170);
  v->addWidget(table_, 1);

  auto* rowButtons = new QHBoxLayout;
  accept_ = new QPushButton(tr("Accept"), w);
  accept_->setCheckable(true);
  accept_->setToolTip(tr("Confirmed by the inspector: marked in the report"));
  hide_ = new QPushButton(tr("Hide"), w);
  hide_->setCheckable(true);
  hide_->setToolTip(tr("Not an anomaly: left out of the report"));
  showHidden_ = new QCheckBox(tr("Show hidden"), w);
  auto* exportButton = new QPushButton(tr("Export report…"), w);
  exportButton->setObjectName("AnomalyExportReport");
  rowButtons->addWidget(accept_);
  rowButtons->addWidget(hide_);
  rowButtons->addWidget(showHidden_);
  rowButtons->addStretch(1);
  rowButtons->addWidget(exportButton);
  v->addLayout(rowButtons);

  snapshot_ = new QLabel(w);
  snapshot_->setObjectName("AnomalySnapshot");
  snapshot_->setAlignment(Qt::AlignCenter);
  snapshot_->setMinimumHeight(120);
  snapshot_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Minimum);
  snapshot_->setMinimumHeight(200);
  v->addWidget(snapshot_);
  setWidget(w);

  connect(detect_, &QPushButton::clicked, this, &AnomaliesDock::detect);
  connect(cancel_, &QPushButton::clicked, this, &AnomaliesDock::cancel);
  connect(table_, &QTableWidget::itemSelectionChanged, this, &AnomaliesDock::onSelection);
  connect(table_, &QTableWidget::cellChanged, this, &AnomaliesDock::onItemChanged);
  connect(accept_, &QPushButton::toggled, this, [this](bool on) {
    const int id = anomalyIdAt(table_->currentRow());
    if (id > 0 && !filling_) setAccepted(id, on);
  });
  connect(hide_, &QPushButton::toggled, this, [this](bool on) {
    const int id = anomalyIdAt(table_->currentRow());
    if (id > 0 && !filling_) setHidden(id, on);
  });
  connect(showHidden_, &QCheckBox::toggled, this, &AnomaliesDock::setShowHidden);
  // The dialog is the main window's (File > Export report); this button asks it through the action.
  connect(exportButton, &QPushButton::clicked, this, [this] {
    if (QAction* a = window()->findChild<QAction*>("actionExportReport")) a->trigger();
  });
  setMapStore({});
}

AnomaliesDock::~AnomaliesDock() = default;

void AnomaliesDock::setMapStore(const QString& store_path) {
  store_ = store_path;
  ++generation_;
  data_.reset();
  states_.clear();
  fill();
  setBusy(false, store_.isEmpty() ? tr("Open a map (File > Open map…) to detect anomalies on it: a run in the window "
                                       "is inspected from the map.tmdb that `thermomap-cli run` writes.")
                                  : tr("%1: press Detect.").arg(QFileInfo(store_).fileName()));
}

void AnomaliesDock::setThreshold(double delta_k) { delta_->setValue(delta_k); }
void AnomaliesDock::setMinimumArea(double m2) { area_->setValue(m2); }
void AnomaliesDock::setObjectParameters(double emissivity, double reflected_c) {
  emissivity_ = emissivity;
  reflected_c_ = reflected_c;
}

int AnomaliesDock::rowCount() const { return table_->rowCount(); }
int AnomaliesDock::anomalyCount() const { return data_ ? int(data_->anomalies.size()) : 0; }
QString AnomaliesDock::statusText() const { return status_->text(); }

int AnomaliesDock::anomalyIdAt(int row) const {
  if (row < 0 || row >= table_->rowCount()) return -1;
  const QTableWidgetItem* it = table_->item(row, kId);
  return it ? it->data(Qt::DisplayRole).toInt() : -1;
}

void AnomaliesDock::selectRow(int row) { table_->selectRow(row); }

const AnomaliesDock::RowState& AnomaliesDock::state(int id) const {
  static const RowState none;
  return id >= 1 && id <= int(states_.size()) ? states_[std::size_t(id - 1)] : none;
}

void AnomaliesDock::setAccepted(int id, bool on) {
  if (id < 1 || id > int(states_.size())) return;
  states_[std::size_t(id - 1)].accepted = on;
  if (on) states_[std::size_t(id - 1)].hidden = false;
  fill();
}

void AnomaliesDock::setHidden(int id, bool on) {
  if (id < 1 || id > int(states_.size())) return;
  states_[std::size_t(id - 1)].hidden = on;
  if (on) states_[std::size_t(id - 1)].accepted = false;
  fill();
}

void AnomaliesDock::setNote(int id, const QString& note) {
  if (id < 1 || id > int(states_.size())) return;
  states_[std::size_t(id - 1)].note = note;
  fill();
}

void AnomaliesDock::setShowHidden(bool on) {
  show_hidden_ = on;
  if (showHidden_->isChecked() != on) showHidden_->setChecked(on);
  fill();
}

QImage AnomaliesDock::snapshotShown() const { return snapshot_image_; }

void AnomaliesDock::setBusy(bool on, const QString& status) {
  busy_ = on;
  detect_->setEnabled(!on && !store_.isEmpty());
  detect_->setToolTip(store_.isEmpty() ? tr("No map is open: File > Open map…") : tr("Detect anomalies on %1").arg(store_));
  cancel_->setEnabled(on);
  progress_->setVisible(on);
  if (on) progress_->setValue(0);
  status_->setText(status);
}

void AnomaliesDock::fill() {
  // Keeps the selection (by id) and the sort order across a refill.
  const int selected = anomalyIdAt(table_->currentRow());
  filling_ = true;
  table_->setSortingEnabled(false);
  table_->clearContents();
  table_->setRowCount(0);
  if (data_) {
    for (std::size_t k = 0; k < data_->anomalies.size(); ++k) {
      const inspect::Anomaly& a = data_->anomalies[k].anomaly;
      const RowState& s = state(a.id);
      if (s.hidden && !show_hidden_) continue;
      const int r = table_->rowCount();
      table_->insertRow(r);
      table_->setItem(r, kId, numberItem(a.id, 0));
      table_->setItem(r, kClass, textItem(a.hot ? tr("hot") : tr("cold")));
      table_->setItem(r, kSurface, textItem(inspect::surfaceClassName(a.surface)));
      table_->setItem(r, kDelta, numberItem(a.delta_peak_k, 2));
      table_->setItem(r, kArea, numberItem(a.area_m2, 3));
      table_->setItem(r, kTmax, numberItem(a.temp_max_k - kZeroCelsiusK, 1));
      table_->setItem(r, kViews, numberItem(a.views, 0));
      table_->setItem(r, kStatus, textItem(s.hidden ? tr("hidden") : s.accepted ? tr("accepted") : QString()));
      table_->setItem(r, kNote, textItem(s.note, true));
      if (a.hot) table_->item(r, kClass)->setForeground(QColor(200, 40, 30));
      else table_->item(r, kClass)->setForeground(QColor(30, 80, 200));
    }
  }
  table_->setSortingEnabled(true);
  table_->resizeColumnsToContents();
  filling_ = false;
  for (int r = 0; r < table_->rowCount(); ++r)
    if (anomalyIdAt(r) == selected) {
      table_->selectRow(r);
      break;
    }
  onSelection();
}

void AnomaliesDock::onItemChanged(int row, int column) {
  if (filling_ || column != kNote) return;
  const int id = anomalyIdAt(row);
  if (id < 1 || id > int(states_.size())) return;
  states_[std::size_t(id - 1)].note = table_->item(row, column)->text();
}

void AnomaliesDock::onSelection() {
  const int id = anomalyIdAt(table_->currentRow());
  const bool has = data_ && id >= 1 && id <= int(data_->anomalies.size()) && !table_->selectedItems().isEmpty();
  accept_->setEnabled(has);
  hide_->setEnabled(has);
  if (filling_) return;
  {
    const bool f = filling_;
    filling_ = true;
    accept_->setChecked(has && state(id).accepted);
    hide_->setChecked(has && state(id).hidden);
    filling_ = f;
  }
  if (!has) {
    snapshot_->clear();
    snapshot_image_ = QImage();
    snapshot_->setText(data_ ? tr("Select a row: the map flies to it") : QString());
    emit regionSelected(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0, {});
    return;
  }
  const report::SurveyAnomaly& sa = data_->anomalies[std::size_t(id - 1)];
  const inspect::Anomaly& a = sa.anomaly;
  if (sa.snapshot.isNull()) {
    snapshot_->clear();
    snapshot_image_ = QImage();
    snapshot_->setText(tr("No keyframe sees anomaly %1 unhidden").arg(id));
  } else {
    // At most the panel's width and 220 px high, the image's own shape (the snapshot itself is kept whole).
    snapshot_image_ = sa.snapshot;
    snapshot_->setPixmap(QPixmap::fromImage(sa.snapshot.scaled(std::max(160, snapshot_->width()), 220, Qt::KeepAspectRatio,
                                                               Qt::SmoothTransformation)));
  }
  const double radius = std::max(0.5, 0.5 * (a.extent_hi - a.extent_lo).norm());
  std::vector<Eigen::Vector3d> outline;
  for (const Vec3& p : inspect::outlineSegments(a)) outline.push_back(p);
  emit regionSelected(a.centroid, a.normal, radius, outline);
}

void AnomaliesDock::detect() {
  if (store_.isEmpty() || busy_) return;
  const quint64 gen = ++generation_;
  setBusy(true, tr("Detecting anomalies on %1…").arg(QFileInfo(store_).fileName()));
  InspectionOptions o;
  o.result_dir = QFileInfo(store_).absolutePath().toStdString();
  o.delta_k = delta_->value();
  o.min_area_m2 = area_->value();
  o.emissivity = emissivity_;
  o.reflected_c = reflected_c_;
  o.quiet = true;
  QPointer<AnomaliesDock> self(this);
  struct Outcome {
    std::shared_ptr<report::SurveyData> data;
    QString error;
    double seconds = 0;
  };
  (void)QtConcurrent::run([self, gen, o] {
    auto out = std::make_shared<Outcome>();
    int last = -1;
    try {
      ParameterRegistry reg;
      declareInspectParameters(reg);
      const Inspection r = runInspection(o, reg, [&](double f) {
        const int pct = int(f * 100);
        if (pct == last) return;
        last = pct;
        QMetaObject::invokeMethod(qApp, [self, gen, pct] {
          if (self && self->generation_ == gen) self->progress_->setValue(pct);
        }, Qt::QueuedConnection);
      });
      out->data = std::make_shared<report::SurveyData>(report::surveyDataFrom(r, o.result_dir));
      out->seconds = r.report.total_s;
    } catch (const std::exception& e) {
      out->error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(qApp, [self, gen, out] {
      if (!self || self->generation_ != gen) return;  // cancelled, or another map opened
      if (!out->data) {
        self->setBusy(false, tr("Detection failed: %1").arg(out->error));
        emit self->detected(false, out->error);
        self->pending_report_.clear();
        return;
      }
      self->data_ = out->data;
      self->states_.assign(self->data_->anomalies.size(), RowState{});
      self->fill();
      int hot = 0;
      for (const auto& a : self->data_->anomalies) hot += a.anomaly.hot;
      const QString msg = tr("%1 anomalies (%2 hot, %3 cold) in %4 s, threshold %5 K")
                              .arg(self->data_->anomalies.size())
                              .arg(hot)
                              .arg(int(self->data_->anomalies.size()) - hot)
                              .arg(out->seconds, 0, 'f', 1)
                              .arg(self->delta_->value(), 0, 'f', 2);
      self->setBusy(false, msg);
      emit self->detected(true, msg);
      if (!self->pending_report_.isEmpty()) {
        const QString path = self->pending_report_;
        self->pending_report_.clear();
        self->writeReport(path);
      }
    }, Qt::QueuedConnection);
  });
}

void AnomaliesDock::cancel() {
  if (!busy_) return;
  ++generation_;
  pending_report_.clear();
  setBusy(false, tr("Detection cancelled (the map is unchanged)."));
  emit detected(false, tr("cancelled"));
}

std::shared_ptr<report::SurveyData> AnomaliesDock::filteredForReport() const {
  auto d = std::make_shared<report::SurveyData>(*data_);
  d->anomalies.clear();
  for (const auto& sa : data_->anomalies) {
    const RowState& s = state(sa.anomaly.id);
    if (s.hidden) continue;
    report::SurveyAnomaly copy = sa;
    copy.accepted = s.accepted;
    copy.note = s.note;
    d->anomalies.push_back(std::move(copy));
  }
  int hidden = 0;
  for (const auto& s : states_) hidden += s.hidden;
  if (hidden)
    d->parameters.emplace_back(tr("Hidden by the inspector"), tr("%1 of %2 detected regions").arg(hidden).arg(states_.size()));
  return d;
}

void AnomaliesDock::exportReport(const QString& path) {
  if (data_ && !busy_) return writeReport(path);
  if (store_.isEmpty()) {
    emit reportWritten(path, false, tr("no map is open: File > Open map… first"));
    return;
  }
  pending_report_ = path;
  if (!busy_) detect();
}

void AnomaliesDock::writeReport(const QString& path) {
  const auto d = filteredForReport();
  setBusy(true, tr("Writing %1…").arg(QFileInfo(path).fileName()));
  progress_->setRange(0, 0);
  QPointer<AnomaliesDock> self(this);
  const quint64 gen = generation_;
  (void)QtConcurrent::run([self, gen, d, path] {
    QString error;
    try {
      report::writeSurveyReport(path.toStdString(), *d);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(qApp, [self, gen, path, error] {
      if (!self) return;
      self->progress_->setRange(0, 100);
      if (self->generation_ == gen)
        self->setBusy(false, error.isEmpty() ? tr("Report written: %1").arg(path) : tr("Report failed: %1").arg(error));
      emit self->reportWritten(path, error.isEmpty(), error.isEmpty() ? path : error);
    }, Qt::QueuedConnection);
  });
}

}  // namespace thermomap::gui
