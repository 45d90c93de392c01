#pragma once
// Export of a run's results or an opened map.tmdb (cloud: PLY/PCD/LAS/CSV, mesh: PLY/OBJ/GLB with the mesher's
// options, trajectory: TUM/KITTI) through the writers of core/mapping, on a worker with a progress bar and
// Cancel; the dialog stays responsive and a cancelled export leaves no file under the target name. A mesh of
// an opened map is rebuilt from the store (keyframes and their depth, as `thermomap-cli export --mesh`).
#include <QDialog>
#include <QTimer>
#include <atomic>
#include <memory>

#include "thermomap/gui/engine_bridge.h"
#include "thermomap/io/session.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/mesher.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;

namespace thermomap::gui {

class ExportDialog : public QDialog {
  Q_OBJECT
 public:
  enum class Kind { Cloud, Mesh, Trajectory };
  ExportDialog(RunOutcomePtr outcome, Colormap colormap, QWidget* parent = nullptr);
  ~ExportDialog() override;

  void setKind(Kind kind);
  // The session's ground truth (its groundtruth.tum), for the trajectory figure's APE; empty: the figure shows
  // the path alone.
  void setGroundTruth(std::vector<TumPose> ground_truth) { ground_truth_ = std::move(ground_truth); }
  void setPath(const QString& path);
  QString path() const;
  // Mesh options (method, support, edge length, smoothing); shown when the kind is Mesh.
  void setMeshParams(const MeshParams& params);
  MeshParams meshParams() const;
  bool isRunning() const { return running_; }
  QString lastMessage() const { return message_; }

 public slots:
  bool startExport();
  void cancelExport();

 signals:
  void exportFinished(bool ok, const QString& message);

 protected:
  void reject() override;  // Esc / close while running cancels first

 private:
  struct Shared {
    std::atomic<double> progress{0};
    std::atomic<bool> cancel{false};
  };
  void fillFormats();
  void browse();
  void onDone(bool ok, const QString& message);

  RunOutcomePtr outcome_;
  std::vector<TumPose> ground_truth_;
  Colormap colormap_;
  QComboBox* kind_;
  QComboBox* format_;
  QComboBox* mesh_method_;
  QSpinBox* min_support_;
  QDoubleSpinBox* max_edge_;
  QCheckBox* smooth_;
  QWidget* mesh_box_;
  QLineEdit* path_;
  QProgressBar* progress_;
  QLabel* status_;
  QPushButton* export_;
  QPushButton* cancel_;
  QTimer poll_;
  std::shared_ptr<Shared> shared_;
  bool running_ = false;
  QString message_;
};

}  // namespace thermomap::gui
