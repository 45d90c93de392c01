// The wizard itself (pages, navigation, stall meter) and its first page: the source and the board.
#include "thermomap/gui/calib_wizard.h"

#include <QButtonGroup>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSettings>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>

#include "calib_pages.h"
#include "thermomap/gui/live_controller.h"

namespace thermomap::gui {

CalibState& calibState(QWizardPage* page) { return calibWizard(page)->state(); }
CalibWizard* calibWizard(QWizardPage* page) {
  for (QObject* o = page; o; o = o->parent())
    if (auto* w = qobject_cast<CalibWizard*>(o)) return w;
  return nullptr;
}

// The GUI thread's heartbeat: a 2 ms timer; the longest gap between its ticks is the worst stall.
struct CalibWizard::StallMeter {
  QTimer timer;
  QElapsedTimer clock;
  qint64 last_ns = 0;
  double max_ms = 0;
};

CalibWizard::CalibWizard(LiveController* live, QWidget* parent)
    : QWizard(parent), state_(std::make_unique<CalibState>()), live_(live), stall_(std::make_unique<StallMeter>()) {
  setObjectName("CalibWizard");
  setWindowTitle(tr("Calibrate rig"));
  setWizardStyle(QWizard::ClassicStyle);
  setOption(QWizard::NoBackButtonOnStartPage);
  setPage(kSourcePage, new CalibSourcePage(this));
  setPage(kCapturePage, new CalibCapturePage(this));
  setPage(kIntrinsicsPage, new CalibIntrinsicsPage(this));
  setPage(kExtrinsicsPage, new CalibExtrinsicsPage(this));
  setPage(kVerifyPage, new CalibVerifyPage(this));
  setPage(kSavePage, new CalibSavePage(this));
  setStartId(kSourcePage);
  resize(1100, 820);
  stall_->clock.start();
  stall_->timer.setInterval(2);
  stall_->timer.setTimerType(Qt::PreciseTimer);
  connect(&stall_->timer, &QTimer::timeout, this, [this] {
    const qint64 now = stall_->clock.nsecsElapsed();
    if (stall_->last_ns) stall_->max_ms = std::max(stall_->max_ms, double(now - stall_->last_ns) * 1e-6);
    stall_->last_ns = now;
  });
  stall_->timer.start();
}

CalibWizard::~CalibWizard() = default;

double CalibWizard::maxStallMs() const { return stall_->max_ms; }
void CalibWizard::resetStallMeter() {
  stall_->max_ms = 0;
  stall_->last_ns = 0;
}

void CalibWizard::setSource(CalibSourceKind kind, const QString& path) {
  static_cast<CalibSourcePage*>(page(kSourcePage))->select(kind, path);
}

void CalibWizard::setBoard(const BoardSpec& board) { static_cast<CalibSourcePage*>(page(kSourcePage))->setBoard(board); }

// ---------------------------------------------------------------------------------------------- source page

CalibSourcePage::CalibSourcePage(QWidget* parent) : QWizardPage(parent) {
  setObjectName("CalibSourcePage");
  setTitle(tr("Source and board"));
  setSubTitle(tr("Where the board views come from, and the board you hold."));
  auto* lay = new QVBoxLayout(this);
  auto* src = new QGroupBox(tr("Source"), this);
  auto* sl = new QVBoxLayout(src);
  folder_ = new QRadioButton(tr("Folder of board images (8- or 16-bit PNG, TIFF, JPEG): intrinsics"), src);
  session_ = new QRadioButton(tr("Recorded session (thermal + lidar.pcap): intrinsics, LiDAR extrinsics, verification"), src);
  bag_ = new QRadioButton(tr("ROS bag (its thermal image topic): intrinsics"), src);
  live_ = new QRadioButton(tr("Live camera (File > Connect sensors): intrinsics; record a board session for the extrinsics"), src);
  folder_->setObjectName("SourceFolder");
  session_->setObjectName("SourceSession");
  bag_->setObjectName("SourceBag");
  live_->setObjectName("SourceLive");
  auto* group = new QButtonGroup(this);
  for (QRadioButton* b : {folder_, session_, bag_, live_}) {
    group->addButton(b);
    sl->addWidget(b);
    connect(b, &QRadioButton::toggled, this, [this] { updateInfo(); });
  }
  auto* row = new QHBoxLayout;
  path_ = new QLineEdit(src);
  path_->setObjectName("SourcePath");
  path_->setPlaceholderText(tr("folder, session folder or .bag"));
  auto* browse = new QPushButton(tr("Browse..."), src);
  row->addWidget(path_, 1);
  row->addWidget(browse);
  sl->addLayout(row);
  connect(path_, &QLineEdit::textChanged, this, [this] { updateInfo(); });
  connect(browse, &QPushButton::clicked, this, &CalibSourcePage::browse);
  lay->addWidget(src);

  auto* board = new QGroupBox(tr("Board (remembered)"), this);
  auto* form = new QFormLayout(board);
  cols_ = new QSpinBox(board);
  rows_ = new QSpinBox(board);
  cols_->setObjectName("BoardCols");
  rows_->setObjectName("BoardRows");
  for (QSpinBox* s : {cols_, rows_}) s->setRange(2, 40);
  auto* cr = new QHBoxLayout;
  cr->addWidget(cols_);
  cr->addWidget(new QLabel(tr("x"), board));
  cr->addWidget(rows_);
  cr->addWidget(new QLabel(tr("inner corners (columns x rows)"), board), 1);
  form->addRow(tr("Pattern"), cr);
  square_mm_ = new QDoubleSpinBox(board);
  square_mm_->setObjectName("BoardSquareMm");
  square_mm_->setRange(5, 1000);
  square_mm_->setDecimals(1);
  square_mm_->setSuffix(tr(" mm"));
  form->addRow(tr("Square"), square_mm_);
  plate_w_ = new QDoubleSpinBox(board);
  plate_h_ = new QDoubleSpinBox(board);
  plate_w_->setObjectName("PlateWidth");
  plate_h_->setObjectName("PlateHeight");
  for (QDoubleSpinBox* s : {plate_w_, plate_h_}) {
    s->setRange(0, 5);
    s->setDecimals(3);
    s->setSingleStep(0.05);
    s->setSuffix(tr(" m"));
    s->setSpecialValueText(tr("pattern only"));
  }
  auto* pr = new QHBoxLayout;
  pr->addWidget(plate_w_);
  pr->addWidget(new QLabel(tr("x"), board));
  pr->addWidget(plate_h_);
  pr->addWidget(new QLabel(tr("plate (the LiDAR sees the plate; the pattern centred on it)"), board), 1);
  form->addRow(tr("Plate"), pr);
  lay->addWidget(board);
  auto* ex = new QHBoxLayout;
  extrinsics_only_ = new QCheckBox(tr("Session: extrinsics only, with the intrinsics of"), this);
  extrinsics_only_->setObjectName("ExtrinsicsOnly");
  extrinsics_only_->setToolTip(tr("Intrinsics calibrated before (e.g. from a longer recording that fills the bars)"));
  intrinsics_yaml_ = new QLineEdit(this);
  intrinsics_yaml_->setObjectName("IntrinsicsYaml");
  intrinsics_yaml_->setPlaceholderText(tr("calibration.yaml (default: the session's)"));
  ex->addWidget(extrinsics_only_);
  ex->addWidget(intrinsics_yaml_, 1);
  lay->addLayout(ex);
  connect(extrinsics_only_, &QCheckBox::toggled, this, [this] { updateInfo(); });
  info_ = new QLabel(this);
  info_->setObjectName("SourceInfo");
  info_->setWordWrap(true);
  lay->addWidget(info_);
  lay->addStretch(1);

  QSettings s;
  cols_->setValue(s.value("calibration/board_cols", 9).toInt());
  rows_->setValue(s.value("calibration/board_rows", 7).toInt());
  square_mm_->setValue(s.value("calibration/square_mm", 80.0).toDouble());
  plate_w_->setValue(s.value("calibration/plate_w_m", 1.0).toDouble());
  plate_h_->setValue(s.value("calibration/plate_h_m", 0.8).toDouble());
  const int k = s.value("calibration/source_kind", 1).toInt();
  (k == 0 ? folder_ : k == 2 ? bag_ : session_)->setChecked(true);
  path_->setText(s.value("calibration/source_path").toString());
}

void CalibSourcePage::select(CalibSourceKind kind, const QString& path) {
  (kind == CalibSourceKind::Folder ? folder_ : kind == CalibSourceKind::Session ? session_
                                            : kind == CalibSourceKind::Bag      ? bag_ : live_)
      ->setChecked(true);
  path_->setText(path);
  updateInfo();
}

void CalibSourcePage::setBoard(const BoardSpec& b) {
  cols_->setValue(b.cols);
  rows_->setValue(b.rows);
  square_mm_->setValue(b.square_m * 1000);
  plate_w_->setValue(b.board_width_m);
  plate_h_->setValue(b.board_height_m);
}

CalibSourceKind CalibSourcePage::kind() const {
  if (folder_->isChecked()) return CalibSourceKind::Folder;
  if (bag_->isChecked()) return CalibSourceKind::Bag;
  if (live_->isChecked()) return CalibSourceKind::Live;
  return CalibSourceKind::Session;
}

void CalibSourcePage::initializePage() {
  LiveController* live = calibWizard(this)->live();
  live_->setEnabled(live && live->isConnected());
  if (!live_->isEnabled() && live_->isChecked()) session_->setChecked(true);
  updateInfo();
}

void CalibSourcePage::browse() {
  QString p;
  if (kind() == CalibSourceKind::Bag)
    p = QFileDialog::getOpenFileName(this, tr("ROS bag"), path_->text(), tr("ROS bags (*.bag)"));
  else
    p = QFileDialog::getExistingDirectory(this, kind() == CalibSourceKind::Folder ? tr("Folder of board images")
                                                                                 : tr("Session folder"),
                                          path_->text());
  if (!p.isEmpty()) path_->setText(p);
}

void CalibSourcePage::updateInfo() {
  const CalibSourceKind k = kind();
  path_->setEnabled(k != CalibSourceKind::Live);
  extrinsics_only_->setEnabled(k == CalibSourceKind::Session);
  intrinsics_yaml_->setEnabled(k == CalibSourceKind::Session && extrinsics_only_->isChecked());
  QString msg;
  if (k == CalibSourceKind::Live) {
    LiveController* live = calibWizard(this) ? calibWizard(this)->live() : nullptr;
    msg = live && live->isConnected() ? tr("Live: %1").arg(live->description())
                                      : tr("No live sensors connected (File > Connect sensors).");
  } else if (!path_->text().isEmpty()) {
    const QFileInfo fi(path_->text());
    if (!fi.exists()) msg = tr("%1 does not exist").arg(path_->text());
    else if (k == CalibSourceKind::Bag && !fi.isFile()) msg = tr("%1: expected a .bag file").arg(path_->text());
    else if (k != CalibSourceKind::Bag && !fi.isDir()) msg = tr("%1: expected a folder").arg(path_->text());
    else if (k == CalibSourceKind::Session && !QFileInfo::exists(path_->text() + "/session.yaml"))
      msg = tr("%1: no session.yaml (not a session folder)").arg(path_->text());
  }
  info_->setText(msg);
  emit completeChanged();
}

bool CalibSourcePage::isComplete() const {
  const CalibSourceKind k = kind();
  if (k == CalibSourceKind::Live) {
    auto* w = static_cast<CalibWizard*>(wizard());
    return w && w->live() && w->live()->isConnected();
  }
  const QFileInfo fi(path_->text());
  if (!fi.exists()) return false;
  if (k == CalibSourceKind::Bag) return fi.isFile();
  if (k == CalibSourceKind::Session) return fi.isDir() && QFileInfo::exists(path_->text() + "/session.yaml");
  return fi.isDir();
}

bool CalibSourcePage::validatePage() {
  CalibState& st = calibState(this);
  st = CalibState{};
  st.kind = kind();
  st.path = path_->text();
  st.board.cols = cols_->value();
  st.board.rows = rows_->value();
  st.board.square_m = square_mm_->value() / 1000.0;
  st.board.board_width_m = plate_w_->value();
  st.board.board_height_m = plate_h_->value();
  if ((st.board.board_width_m > 0 && st.board.board_width_m < (st.board.cols + 1) * st.board.square_m - 1e-9) ||
      (st.board.board_height_m > 0 && st.board.board_height_m < (st.board.rows + 1) * st.board.square_m - 1e-9)) {
    info_->setText(tr("The plate (%1 x %2 m) is smaller than the pattern's %3 x %4 squares of %5 mm.")
                       .arg(st.board.board_width_m)
                       .arg(st.board.board_height_m)
                       .arg(st.board.cols + 1)
                       .arg(st.board.rows + 1)
                       .arg(st.board.square_m * 1000));
    return false;
  }
  st.extrinsics_only = st.kind == CalibSourceKind::Session && extrinsics_only_->isChecked();
  if (st.kind == CalibSourceKind::Session) {
    try {
      st.previous = loadCalibrationYaml(st.path.toStdString() + "/calibration.yaml");
    } catch (const std::exception& e) {
      if (st.extrinsics_only && intrinsics_yaml_->text().isEmpty()) {
        info_->setText(QString::fromStdString(e.what()));
        return false;
      }
    }
  }
  if (st.extrinsics_only) {
    const QString y = intrinsics_yaml_->text().isEmpty() ? st.path + "/calibration.yaml" : intrinsics_yaml_->text();
    try {
      const RigCalibration rig = loadCalibrationYaml(y.toStdString());
      IntrinsicsResult r;
      r.camera = rig.camera;
      st.intrinsics = r;
      st.width = rig.camera.width;
      st.height = rig.camera.height;
    } catch (const std::exception& e) {
      info_->setText(QString::fromStdString(e.what()));
      return false;
    }
  }
  QSettings s;
  s.setValue("calibration/board_cols", st.board.cols);
  s.setValue("calibration/board_rows", st.board.rows);
  s.setValue("calibration/square_mm", square_mm_->value());
  s.setValue("calibration/plate_w_m", st.board.board_width_m);
  s.setValue("calibration/plate_h_m", st.board.board_height_m);
  if (st.kind != CalibSourceKind::Live) {
    s.setValue("calibration/source_kind", st.kind == CalibSourceKind::Folder ? 0 : st.kind == CalibSourceKind::Bag ? 2 : 1);
    s.setValue("calibration/source_path", st.path);
  }
  return true;
}

int CalibSourcePage::nextId() const {
  return kind() == CalibSourceKind::Session && extrinsics_only_->isChecked() ? CalibWizard::kExtrinsicsPage
                                                                              : CalibWizard::kCapturePage;
}

}  // namespace thermomap::gui
