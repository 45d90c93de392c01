#include "thermomap/gui/export_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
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
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>
#include <exception>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/writers.h"
#include "thermomap/plot/trajectory_figure.h"

namespace thermomap::gui {

namespace {
struct Cancelled {};

// The trajectory figure (plot/, as `thermomap-cli eval --plot`): against the session's ground truth when it has
// one (SE(3)-aligned, evo's definitions), else the path alone; the loop closures drawn.
void writeFigure(const std::string& path, const std::vector<TimedPose>& trajectory, const std::vector<TumPose>& gt,
                 const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& loops) {
  const PoseTrajectory est = stampedTrajectory(trajectory), ref = tumTrajectory(gt);
  plot::FigureOptions o;
  o.loop_edges = loops;
  o.title = "ThermoMap run";
  plot::writeTrajectoryFigure(path, ref.empty() ? trajectoryWithoutReference(est) : evaluateTrajectory(ref, est, EvalOptions{}), o);
}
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
      mesh_method_(new QComboBox(this)),
      min_support_(new QSpinBox(this)),
      max_edge_(new QDoubleSpinBox(this)),
      smooth_(new QCheckBox(tr("Project vertices onto their local plane"), this)),
      mesh_box_(new QWidget(this)),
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
  // Mesh options (core/mapping MeshParams, as `thermomap-cli export --mesh-method`).
  auto* meshForm = new QFormLayout(mesh_box_);
  meshForm->setContentsMargins(0, 0, 0, 0);
  mesh_method_->setObjectName("ExportMeshMethod");
  mesh_method_->addItem(tr("Greedy projection (only surface that was seen)"), int(MeshMethod::GreedyProjection));
  mesh_method_->addItem(tr("Poisson (watertight, trimmed to the points)"), int(MeshMethod::Poisson));
  mesh_method_->addItem(tr("TSDF (volumetric fusion of the LiDAR sweeps)"), int(MeshMethod::Tsdf));
  meshForm->addRow(tr("Mesh method"), mesh_method_);
  min_support_->setObjectName("ExportMeshMinSupport");
  min_support_->setRange(1, 50);
  min_support_->setToolTip(tr("Raw depth points a voxel needs to become a vertex"));
  meshForm->addRow(tr("Min support"), min_support_);
  max_edge_->setObjectName("ExportMeshMaxEdge");
  max_edge_->setRange(0.0, 10.0);
  max_edge_->setDecimals(3);
  max_edge_->setSingleStep(0.05);
  max_edge_->setSuffix(tr(" m"));
  max_edge_->setSpecialValueText(tr("auto (3 voxels)"));
  max_edge_->setToolTip(tr("Longer triangle edges are trimmed"));
  meshForm->addRow(tr("Max edge"), max_edge_);
  smooth_->setObjectName("ExportMeshSmooth");
  meshForm->addRow(QString(), smooth_);
  layout->addWidget(mesh_box_);
  setMeshParams(MeshParams{});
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

void ExportDialog::setMeshParams(const MeshParams& p) {
  mesh_method_->setCurrentIndex(mesh_method_->findData(int(p.method)));
  min_support_->setValue(p.min_support);
  max_edge_->setValue(p.max_edge_m);
  smooth_->setChecked(p.smooth);
}

MeshParams ExportDialog::meshParams() const {
  MeshParams p;
  p.method = MeshMethod(mesh_method_->currentData().toInt());
  p.min_support = min_support_->value();
  p.max_edge_m = max_edge_->value();
  p.smooth = smooth_->isChecked();
  return p;
}

void ExportDialog::fillFormats() {
  mesh_box_->setVisible(Kind(kind_->currentData().toInt()) == Kind::Mesh);
  QSignalBlocker block(format_);
  format_->clear();
  switch (Kind(kind_->currentData().toInt())) {
    case Kind::Cloud: format_->addItems({"ply", "pcd", "las", "csv"}); break;
    case Kind::Mesh: format_->addItems({"ply", "obj", "glb"}); break;
    case Kind::Trajectory: format_->addItems({"tum", "kitti", "png", "svg", "pdf"}); break;  // figures: plot/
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
  mesh_box_->setEnabled(false);
  cancel_->setText(tr("Cancel"));
  status_->setText(tr("Exporting to %1 ...").arg(path_->text()));
  progress_->setValue(0);
  poll_.start();

  std::shared_ptr<Shared> shared = shared_;
  RunOutcomePtr outcome = outcome_;
  const Colormap cm = colormap_;
  const MeshParams mesh_params = meshParams();
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher] {
    watcher->deleteLater();
    const Result r = watcher->result();
    onDone(r.ok, r.message);
  });
  std::vector<TumPose> gt = ground_truth_;
  watcher->setFuture(QtConcurrent::run([shared, outcome, gt, cm, kind, path, mesh_params]() -> Result {
    const ProgressFn progress = [shared](double f) {
      if (shared->cancel) throw Cancelled{};  // unwinds out of the writer; it leaves only FILE.partial
      shared->progress = f;
    };
    try {
      if (kind == Kind::Trajectory) {
        if (outcome->trajectory.empty()) return {false, "no trajectory to export"};
        const std::string ext = QFileInfo(QString::fromStdString(path)).suffix().toLower().toStdString();
        if (ext == "png" || ext == "svg" || ext == "pdf") {
          writeFigure(path, outcome->trajectory, gt, outcome->loop_edges);
          return {true, QString::fromStdString("wrote the trajectory figure " + path +
                                               (gt.empty() ? " (no ground truth: the path alone)" : ""))};
        }
        exportTrajectory(path, outcome->trajectory);
      } else {
        if (!outcome->cloud || outcome->cloud->empty()) return {false, "the map has no points to export"};
        ColorScale scale = ColorScale::fromQuantiles(cm, outcome->cloud->temp_k.data(), outcome->cloud->size());
        if (kind == Kind::Cloud) {
          writeCloud(path, *outcome->cloud, scale, progress);
        } else {
          // A run's builder, or one rebuilt from an opened store (keyframes, depth and frames).
          std::shared_ptr<const MapBuilder> builder = outcome->map_builder;
          double f0 = 0.0;
          if (!builder && !outcome->map_store.empty()) {
            const MapStore store = MapStore::open(outcome->map_store);
            MapParams mp;
            if (auto v = store.parameter("mapping.voxel_m")) mp.voxel_m = std::stod(*v);
            builder = std::make_shared<const MapBuilder>(
                mapBuilderFromStore(store, mp, [&](double f) { progress(0.3 * f); }));
            if (builder->keyframeCount() == 0) return {false, QString::fromStdString(outcome->map_store + ": no keyframes to mesh")};
            f0 = 0.3;
          }
          if (!builder) return {false, "no map to mesh: run SLAM or open a map.tmdb"};
          MeshReport rep;
          const ThermoMesh mesh =
              buildMesh(*builder, mesh_params, [&](double f) { progress(f0 + (0.95 - f0) * f); }, &rep);
          if (shared->cancel) throw Cancelled{};
          if (mesh.triangleCount() == 0) return {false, "the mesh has no triangles (fewer min support or a longer max edge?)"};
          writeMesh(path, mesh, scale);
          shared->progress = 1.0;
          return {true, QString::fromStdString("wrote " + path + ": " + std::to_string(mesh.vertexCount()) + " vertices, " +
                                               std::to_string(mesh.triangleCount()) + " triangles (" +
                                               meshMethodName(rep.method) + ")")};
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
  mesh_box_->setEnabled(true);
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
