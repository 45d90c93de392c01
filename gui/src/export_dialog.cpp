#include "thermomap/gui/export_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>
#include <exception>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/writers.h"

namespace thermomap::gui {

namespace {
struct Cancelled {};
struct Result {
  bool ok = false;
  QString message;
};
}  // namespace

ExportDialog::ExportDialog(RunOutcomePtr outcome, Colormap colormap, QWidget* parent)
    : QDialog(parent),
      outcome_(std::move(outcome)),
      colormap_(colormap),
      kind_(new QComboBox(this)),
      format_(new QComboBox(this)),
      path_(new QLineEdit(this)),
      progress_(new QProgressBar(this)),
      status_(new QLabel(this)),
      export_(new QPushButton(tr("Export"), this)),
      cancel_(new QPushButton(tr("Close"), this)) {
  setObjectName("ExportDialog");
  setWindowTitle(tr("Export"));
  setMinimumWidth(520);
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  kind_->setObjectName("ExportKind");
  kind_->addItem(tr("Point cloud"), int(Kind::Cloud));
  kind_->addItem(tr("Mesh"), int(Kind::Mesh));
  kind_->addItem(tr("Trajectory"), int(Kind::Trajectory));
  form->addRow(tr("What"), kind_);
  format_->setObjectName("ExportFormat");
  form->addRow(tr("Format"), format_);
  auto* row = new QHBoxLayout;
  path_->setObjectName("ExportPath");
  row->addWidget(path_, 1);
  auto* browseButton = new QToolButton(this);
  browseButton->setText(QStringLiteral("..."));
  row->addWidget(browseButton);
  form->addRow(tr("File"), row);
  layout->addLayout(form);
  progress_->setObjectName("ExportProgress");
  progress_->setRange(0, 1000);
  progress_->setValue(0);
  layout->addWidget(progress_);
  status_->setWordWrap(true);
  layout->addWidget(status_);
  auto* buttons = new QDialogButtonBox(this);
  export_->setObjectName("ExportButton");
  cancel_->setObjectName("ExportCancel");
  buttons->addButton(export_, QDialogButtonBox::AcceptRole);
  buttons->addButton(cancel_, QDialogButtonBox::RejectRole);
  layout->addWidget(buttons);

  const QString dir = QSettings().value("export/dir", QDir::homePath()).toString();
  path_->setText(QDir(dir).filePath("thermomap-map.ply"));
  fillFormats();
  connect(kind_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { fillFormats(); });
  connect(format_, &QComboBox::currentTextChanged, this, [this](const QString& ext) {
    if (ext.isEmpty()) return;
    QFileInfo fi(path_->text());
    path_->setText(fi.dir().filePath(fi.completeBaseName() + "." + ext));
  });
  connect(browseButton, &QToolButton::clicked, this, &ExportDialog::browse);
  connect(export_, &QPushButton::clicked, this, &ExportDialog::startExport);
  connect(cancel_, &QPushButton::clicked, this, [this] {
    if (running_)
      cancelExport();
    else
      reject();
  });
  poll_.setInterval(50);
  connect(&poll_, &QTimer::timeout, this, [this] {
    if (shared_) progress_->setValue(int(std::lround(shared_->progress * 1000)));
  });
  const bool hasMap = outcome_ && outcome_->cloud && !outcome_->cloud->empty();
  status_->setText(hasMap ? tr("%1 map points, %2 poses").arg(outcome_->cloud->size()).arg(outcome_->trajectory.size())
                          : tr("No map yet: run SLAM on a session first."));
}

ExportDialog::~ExportDialog() {
  if (shared_) shared_->cancel = true;  // the worker owns its copy of the shared state
}

void ExportDialog::fillFormats() {
  QSignalBlocker block(format_);
  format_->clear();
  switch (Kind(kind_->currentData().toInt())) {
    case Kind::Cloud: format_->addItems({"ply", "pcd", "las", "csv"}); break;
    case Kind::Mesh: format_->addItems({"ply", "obj", "glb"}); break;
    case Kind::Trajectory: format_->addItems({"tum", "kitti"}); break;
  }
  QFileInfo fi(path_->text());
  path_->setText(fi.dir().filePath(fi.completeBaseName() + "." + format_->currentText()));
}

void ExportDialog::setKind(Kind kind) { kind_->setCurrentIndex(kind_->findData(int(kind))); }
void ExportDialog::setPath(const QString& path) { path_->setText(path); }
QString ExportDialog::path() const { return path_->text(); }

void ExportDialog::browse() {
  const QString p = QFileDialog::getSaveFileName(this, tr("Export to"), path_->text());
  if (!p.isEmpty()) path_->setText(p);
}

bool ExportDialog::startExport() {
  if (running_) return false;
  if (!outcome_) {
    onDone(false, tr("Nothing to export: run SLAM on a session first."));
    return false;
  }
  const Kind kind = Kind(kind_->currentData().toInt());
  const std::string path = QDir::cleanPath(path_->text()).toStdString();
  QSettings().setValue("export/dir", QFileInfo(path_->text()).absolutePath());
  shared_ = std::make_shared<Shared>();
  running_ = true;
  export_->setEnabled(false);
  kind_->setEnabled(false);
  format_->setEnabled(false);
  cancel_->setText(tr("Cancel"));
  status_->setText(tr("Exporting to %1 ...").arg(path_->text()));
  progress_->setValue(0);
  poll_.start();

  std::shared_ptr<Shared> shared = shared_;
  RunOutcomePtr outcome = outcome_;
  const Colormap cm = colormap_;
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher] {
    watcher->deleteLater();
    const Result r = watcher->result();
    onDone(r.ok, r.message);
  });
  watcher->setFuture(QtConcurrent::run([shared, outcome, cm, kind, path]() -> Result {
    const ProgressFn progress = [shared](double f) {
      if (shared->cancel) throw Cancelled{};  // unwinds out of the writer; it leaves only FILE.partial
      shared->progress = f;
    };
    try {
      if (kind == Kind::Trajectory) {
        if (outcome->trajectory.empty()) return {false, "no trajectory to export"};
        exportTrajectory(path, outcome->trajectory);
      } else {
        if (!outcome->cloud || outcome->cloud->empty()) return {false, "the map has no points to export"};
        ColorScale scale = ColorScale::fromQuantiles(cm, outcome->cloud->temp_k.data(), outcome->cloud->size());
        if (kind == Kind::Cloud) {
          writeCloud(path, *outcome->cloud, scale, progress);
        } else {
          if (!outcome->map_builder) return {false, "no map builder to mesh"};
          const ThermoMesh mesh = buildMesh(*outcome->map_builder, {}, [&](double f) { progress(0.95 * f); });
          if (shared->cancel) throw Cancelled{};
          writeMesh(path, mesh, scale);
        }
      }
      shared->progress = 1.0;
      return {true, QString::fromStdString("wrote " + path)};
    } catch (const Cancelled&) {
      QFile::remove(QString::fromStdString(path + ".partial"));
      return {false, "export cancelled; nothing written"};
    } catch (const std::exception& e) {
      return {false, QString::fromStdString(e.what())};
    }
  }));
  return true;
}

void ExportDialog::cancelExport() {
  if (shared_) shared_->cancel = true;
  status_->setText(tr("Cancelling ..."));
}

void ExportDialog::onDone(bool ok, const QString& message) {
  running_ = false;
  poll_.stop();
  if (ok) progress_->setValue(1000);
  export_->setEnabled(true);
  kind_->setEnabled(true);
  format_->setEnabled(true);
  cancel_->setText(tr("Close"));
  message_ = message;
  status_->setText(ok ? message : QStringLiteral("<span style='color:#e06040'>%1</span>").arg(message.toHtmlEscaped()));
  emit exportFinished(ok, message);
}

void ExportDialog::reject() {
  if (running_) {
    cancelExport();
    return;
  }
  QDialog::reject();
}

}  // namespace thermomap::gui
