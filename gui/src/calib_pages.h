#pragma once
// The calibration wizard's pages (private to tm_gui). Each page owns its widgets and its worker job.
#include <QWizardPage>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <set>

#include "calib_widgets.h"
#include "calib_worker.h"
#include "thermomap/gui/calib_wizard.h"
#include "thermomap/gui/engine_bridge.h"

class QButtonGroup;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QRadioButton;
class QSpinBox;
class QTableWidget;

namespace thermomap::gui {

class BoardScatter3D;

CalibState& calibState(QWizardPage* page);
CalibWizard* calibWizard(QWizardPage* page);

class CalibSourcePage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibSourcePage(QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;
  bool validatePage() override;
  int nextId() const override;
  void select(CalibSourceKind kind, const QString& path);
  void setBoard(const BoardSpec& b);

 private:
  CalibSourceKind kind() const;
  void browse();
  void updateInfo();
  QRadioButton *folder_, *session_, *bag_, *live_;
  QLineEdit* path_;
  QSpinBox *cols_, *rows_;
  QDoubleSpinBox *square_mm_, *plate_w_, *plate_h_;
  QLabel* info_;
  QCheckBox* extrinsics_only_;
  QLineEdit* intrinsics_yaml_;
};

// Newest live frame handed from the GUI thread (the live bridge's snapshots) to the capture job.
struct LiveFeed {
  std::mutex m;
  std::condition_variable cv;
  ThermalFramePtr frame;
  bool stop = false;
};

struct CaptureSnapshot {
  QImage image;
  std::vector<Eigen::Vector2d> corners;
  bool found = false;
  QString verdict;
  std::vector<BoardView> kept;
  CoverageAssessment assessment;
  CoverageGrid grid;
  PoseHint hint;
  std::size_t position = 0, total = 0, examined = 0, detected = 0;
  int width = 0, height = 0;
};

class CalibCapturePage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibCapturePage(QWidget* parent = nullptr);
  ~CalibCapturePage() override;
  void initializePage() override;
  void cleanupPage() override;
  bool isComplete() const override;
  bool validatePage() override;
  bool isBusy() const { return job_.busy(); }

 private:
  void startCapture();
  void finishLive();
  void show(const CaptureSnapshot& s);
  void finished(const CaptureSnapshot& final_coverage);  // its image and corners unused
  void failed(const QString& message);
  void updateGate();
  void cancelCapture();

  CalibJob job_;
  std::shared_ptr<NewestSlot<CaptureSnapshot>> slot_;
  std::shared_ptr<std::atomic<bool>> take_;
  std::shared_ptr<LiveFeed> feed_;
  QMetaObject::Connection live_conn_;
  ImageCanvas* view_;
  QProgressBar* bars_[4];
  HeatMapWidget* heat_;
  QLabel *count_, *hint_, *reason_, *status_;
  QPushButton *take_button_, *cancel_, *stop_live_;
  QProgressBar* progress_;
  CoverageAssessment assessment_;
  bool error_ = false;
};

class CalibIntrinsicsPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibIntrinsicsPage(QWidget* parent = nullptr);
  void initializePage() override;
  void cleanupPage() override;
  bool isComplete() const override;
  int nextId() const override;
  bool isBusy() const { return job_.busy(); }

  struct Settings {
    std::set<std::size_t> dropped;  // view indices (into CalibState::views) dropped by hand
    bool auto_outliers = true;
  };
  const Settings& settings() const { return settings_; }

 private:
  void solve();
  void solved(const IntrinsicsResult& r, const std::vector<std::size_t>& inputs);
  void showView(int view);
  void dropSelected();
  void undo();
  void setAuto(bool on);

  CalibJob job_, preview_job_;
  Settings settings_;
  std::vector<Settings> history_;
  QLabel *result_, *outliers_, *status_;
  RmsBarChart* chart_;
  ImageCanvas* residuals_;
  QPushButton *drop_, *undo_, *cancel_;
  QCheckBox *auto_, *undistort_;
  QLabel* arrow_scale_;
  bool error_ = false;
  std::vector<double> rms_;                 // per CalibState::views (dropped views: PnP with the new camera)
  std::vector<std::optional<SE3>> poses_;   // board pose per view
  int shown_ = -1;
};

class CalibExtrinsicsPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibExtrinsicsPage(QWidget* parent = nullptr);
  void initializePage() override;
  void cleanupPage() override;
  bool isComplete() const override;
  int nextId() const override;
  bool isBusy() const { return job_.busy(); }

 private:
  void run();
  void showPose(int row);
  CalibJob job_;
  QLabel *status_, *result_, *advice_;
  QProgressBar* progress_;
  QTableWidget* views_;
  QListWidget* rejected_;
  ConditionGauge* gauge_;
  PlanePointsView* plane_;
  BoardScatter3D* cloud_;
  QPushButton* cancel_;
  QCheckBox* skip_;
};

class CalibVerifyPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibVerifyPage(QWidget* parent = nullptr);
  void initializePage() override;
  bool isBusy() const { return job_.busy(); }
  double newScore() const { return new_score_; }
  double oldScore() const { return old_score_; }

 private:
  void render(int index);
  CalibJob job_;
  QComboBox* frame_;
  ImageCanvas *new_view_, *old_view_;
  QLabel *status_, *scores_;
  double new_score_ = 0, old_score_ = 0;
};

class CalibSavePage : public QWizardPage {
  Q_OBJECT
 public:
  explicit CalibSavePage(QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;
  bool isBusy() const { return job_.busy(); }

 private:
  void save();
  CalibJob job_;
  QRadioButton *into_session_, *to_file_;
  QLineEdit *yaml_path_, *report_path_;
  QCheckBox* report_;
  QPushButton* save_;
  QLabel* status_;
  bool saved_ = false;
};

}  // namespace thermomap::gui
