#pragma once
// The Anomalies panel: detection on the open map (core/engine's runInspection on a worker, the same as
// `thermomap-cli anomalies`), a sortable table of the regions, the selected region's keyframe snapshot with its
// outline, accept / hide / a note per row, and File > Export report (the report/ library, as `thermomap-cli
// report`, with the hidden rows left out and the notes printed). Selecting a row asks the map to fly to the
// region and outline it (regionSelected).
#include <QDockWidget>
#include <QImage>
#include <QString>
#include <memory>
#include <vector>

#include <Eigen/Core>

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QTableWidget;

namespace thermomap::report {
struct SurveyData;
}

namespace thermomap::gui {

class AnomaliesDock : public QDockWidget {
  Q_OBJECT
 public:
  explicit AnomaliesDock(QWidget* parent = nullptr);
  ~AnomaliesDock() override;

  // The map store to inspect (RESULT_DIR/map.tmdb); empty: none (Detect is disabled with the reason).
  void setMapStore(const QString& store_path);
  QString mapStore() const { return store_; }
  // Detection settings (defaults: the registry's inspect.delta_k / inspect.min_area_m2; emissivity 1).
  void setThreshold(double delta_k);
  void setMinimumArea(double m2);
  void setObjectParameters(double emissivity, double reflected_c);

  // Rows in the table (hidden rows count only while "Show hidden" is on) / all detected anomalies.
  int rowCount() const;
  int anomalyCount() const;
  bool busy() const { return busy_; }
  QString statusText() const;
  // The anomaly id shown in table row `row` (after sorting), -1 when out of range.
  int anomalyIdAt(int row) const;
  void selectRow(int row);
  // Per anomaly id: accepted / hidden / note (kept for the report; cleared by a new detection).
  void setAccepted(int id, bool on);
  void setHidden(int id, bool on);
  void setNote(int id, const QString& note);
  void setShowHidden(bool on);
  QImage snapshotShown() const;  // the selected anomaly's snapshot (null when none)
  QTableWidget* table() const { return table_; }
  const report::SurveyData* data() const { return data_.get(); }  // the last detection (null: none)

 public slots:
  void detect();  // on a worker; detected() when done
  void cancel();  // the panel is free at once; the running detection's result is discarded
  // On a worker (detecting first when nothing was detected); reportWritten() when done.
  void exportReport(const QString& path);

 signals:
  void detected(bool ok, const QString& message);
  void reportWritten(const QString& path, bool ok, const QString& message);
  // The selected region: centre, its surface's normal (the side it was seen from), a radius that frames it,
  // and its outline as 3D segments (point pairs). An empty outline: the selection was cleared.
  void regionSelected(const Eigen::Vector3d& centroid, const Eigen::Vector3d& normal, double radius,
                      const std::vector<Eigen::Vector3d>& outline);

 private:
  struct RowState {
    bool accepted = false, hidden = false;
    QString note;
  };
  void fill();
  void onSelection();
  void onItemChanged(int row, int column);
  void setBusy(bool on, const QString& status);
  const RowState& state(int id) const;
  std::shared_ptr<report::SurveyData> filteredForReport() const;
  void writeReport(const QString& path);

  QString store_;
  double delta_k_ = -1, min_area_m2_ = -1, emissivity_ = 1.0, reflected_c_ = 20.0;
  std::shared_ptr<report::SurveyData> data_;
  std::vector<RowState> states_;  // by anomaly index (id - 1 order of data_->anomalies)
  bool busy_ = false, filling_ = false, show_hidden_ = false;
  quint64 generation_ = 0;
  QString pending_report_;  // exportReport() waiting for a detection

  QDoubleSpinBox* delta_ = nullptr;
  QDoubleSpinBox* area_ = nullptr;
  QPushButton* detect_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* status_ = nullptr;
  QTableWidget* table_ = nullptr;
  QPushButton* accept_ = nullptr;
  QPushButton* hide_ = nullptr;
  QCheckBox* showHidden_ = nullptr;
  QLabel* snapshot_ = nullptr;
  QImage snapshot_image_;
};

}  // namespace thermomap::gui
