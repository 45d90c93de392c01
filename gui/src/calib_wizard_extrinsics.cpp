// LiDAR extrinsics from a recorded board session: the engine's calibrateSessionExtrinsics() (as
// `thermomap-cli calibrate extrinsics`, with the wizard's intrinsics) on a worker with Cancel; per pose the
// LiDAR board points (points, rings, plane-fit RMS) drawn in the board plane; the rejected views with their
// reason; the condition number as a gauge naming the missing tilt; T_cam_lidar with its 1-sigma and the
// held-out point-to-plane RMS.
#include <QCheckBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>

#include "calib_pages.h"
#include "calib_scatter3d.h"
#include "thermomap/calib/guidance.h"
#include "thermomap/io/session.h"

namespace thermomap::gui {

namespace {
constexpr double kDeg = M_PI / 180.0;

QString poseText(const SE3& T) {
  const Vec3 t = T.translation(), rpy = T.so3().toRPY() / kDeg;
  return QObject::tr("xyz [%1, %2, %3] m  rpy [%4, %5, %6] deg")
      .arg(t.x(), 0, 'f', 4).arg(t.y(), 0, 'f', 4).arg(t.z(), 0, 'f', 4)
      .arg(rpy.x(), 0, 'f', 3).arg(rpy.y(), 0, 'f', 3).arg(rpy.z(), 0, 'f', 3);
}
}  // namespace

CalibExtrinsicsPage::CalibExtrinsicsPage(QWidget* parent) : QWizardPage(parent), job_(this) {
  setObjectName("CalibExtrinsicsPage");
  setTitle(tr("LiDAR extrinsics"));
  setSubTitle(tr("The board planes seen by the camera and the LiDAR at each still pose give T_cam_lidar."));
  auto* lay = new QVBoxLayout(this);
  progress_ = new QProgressBar(this);
  progress_->setObjectName("ExtrinsicsProgress");
  auto* top = new QHBoxLayout;
  top->addWidget(progress_, 1);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName("CancelWork");
  top->addWidget(cancel_);
  lay->addLayout(top);
  status_ = new QLabel(this);
  status_->setObjectName("ExtrinsicsStatus");
  status_->setWordWrap(true);
  lay->addWidget(status_);
  result_ = new QLabel(this);
  result_->setObjectName("ExtrinsicsResult");
  result_->setStyleSheet("font-family: monospace;");
  result_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  lay->addWidget(result_);
  auto* gl = new QHBoxLayout;
  gl->addWidget(new QLabel(tr("Normal condition"), this));
  gauge_ = new ConditionGauge(this);
  gauge_->setObjectName("ConditionGauge");
  gl->addWidget(gauge_, 1);
  lay->addLayout(gl);
  advice_ = new QLabel(this);
  advice_->setObjectName("TiltAdvice");
  advice_->setWordWrap(true);
  lay->addWidget(advice_);
  auto* mid = new QHBoxLayout;
  views_ = new QTableWidget(0, 4, this);
  views_->setObjectName("ExtrinsicViews");
  views_->setHorizontalHeaderLabels({tr("view"), tr("points"), tr("rings"), tr("plane-fit RMS (mm)")});
  views_->horizontalHeader()->setStretchLastSection(true);
  views_->setSelectionBehavior(QAbstractItemView::SelectRows);
  views_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  mid->addWidget(views_, 2);
  plane_ = new PlanePointsView(this);
  plane_->setObjectName("BoardPointsView");
  mid->addWidget(plane_, 2);
  cloud_ = new BoardScatter3D(this);
  cloud_->setObjectName("BoardPoints3D");
  mid->addWidget(cloud_, 2);
  lay->addLayout(mid, 1);
  lay->addWidget(new QLabel(tr("Views not used"), this));
  rejected_ = new QListWidget(this);
  rejected_->setObjectName("RejectedViews");
  rejected_->setMaximumHeight(110);
  lay->addWidget(rejected_);
  skip_ = new QCheckBox(tr("Skip the extrinsics (keep the session's T_cam_lidar; save the intrinsics only)"), this);
  skip_->setObjectName("SkipExtrinsics");
  lay->addWidget(skip_);
  connect(skip_, &QCheckBox::toggled, this, [this](bool on) {
    calibState(this).skip_extrinsics = on;
    emit completeChanged();
  });
  connect(cancel_, &QPushButton::clicked, this, [this] {
    if (!job_.busy()) {
      run();
      return;
    }
    job_.cancel();
    calibState(this).extrinsics.reset();
    status_->setText(tr("Cancelled: no extrinsic computed. Press Run again, or skip."));
    cancel_->setText(tr("Run again"));
    progress_->setRange(0, 1);
    progress_->setValue(0);
    emit completeChanged();
    emit calibWizard(this)->workFinished(CalibWizard::kExtrinsicsPage, false, status_->text());
  });
  connect(views_, &QTableWidget::currentCellChanged, this, [this](int row) { showPose(row); });
}

void CalibExtrinsicsPage::initializePage() {
  skip_->setChecked(false);
  run();
}

void CalibExtrinsicsPage::cleanupPage() {
  job_.cancel();
  calibState(this).extrinsics.reset();
}

bool CalibExtrinsicsPage::isComplete() const {
  const CalibState& st = static_cast<const CalibWizard*>(wizard())->state();
  return !job_.busy() && (st.extrinsics.has_value() || st.skip_extrinsics);
}

int CalibExtrinsicsPage::nextId() const {
  const CalibState& st = static_cast<const CalibWizard*>(wizard())->state();
  return st.extrinsics && !st.skip_extrinsics ? CalibWizard::kVerifyPage : CalibWizard::kSavePage;
}

void CalibExtrinsicsPage::run() {
  CalibState& st = calibState(this);
  st.extrinsics.reset();
  views_->setRowCount(0);
  rejected_->clear();
  result_->clear();
  advice_->clear();
  gauge_->setCondition(0, 8, 40);
  status_->setStyleSheet(QString());
  status_->setText(tr("Finding the board in the thermal stream and in the LiDAR sweeps..."));
  cancel_->setText(tr("Cancel"));
  progress_->setRange(0, 100);
  progress_->setValue(0);
  const std::string dir = st.path.toStdString();
  const PinholeRadTan cam = st.intrinsics ? st.intrinsics->camera : PinholeRadTan{};
  BoardSpec board = st.board;
  QPointer<CalibExtrinsicsPage> self(this);
  auto post = job_.poster();
  job_.start(
      [=](const CalibJob::Token& cancelled) -> CalibJob::Continuation {
        {
          const SessionReader s(dir);
          if (s.info().width != cam.width || s.info().height != cam.height)
            throw InputError("the intrinsics are for " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                             " images but the session's frames are " + std::to_string(s.info().width) + "x" +
                             std::to_string(s.info().height));
        }
        SessionExtrinsicsOptions opt;
        std::int64_t last = 0;
        opt.stream.on_frame = [&](const StreamFrameEvent& e) {
          if (cancelled) return StreamAction::kStop;
          const std::int64_t now = calibNowMs();
          if (e.total && now - last > 100) {
            last = now;
            const int pc = int(100.0 * double(e.position) / double(e.total));
            post([self, pc] {
              if (self) self->progress_->setValue(pc);
            });
          }
          return StreamAction::kContinue;
        };
        auto r = std::make_shared<SessionExtrinsicsResult>(calibrateSessionExtrinsics(dir, cam, board, opt));
        return [self, r] {
          if (!self) return;
          CalibState& st = calibState(self);
          st.extrinsics = *r;
          self->progress_->setValue(100);
          self->cancel_->setText(tr("Run again"));
          const ExtrinsicsReport& rep = r->report;
          QString text = tr("T_cam_lidar  %1\n1-sigma      rot [%2, %3, %4] deg  trans [%5, %6, %7] mm\n"
                            "point-to-plane RMS %8 mm, held-out views %9 mm; %10 of %11 still views used%12")
                             .arg(poseText(rep.T_cam_lidar))
                             .arg(rep.std_rot_deg.x(), 0, 'f', 3).arg(rep.std_rot_deg.y(), 0, 'f', 3)
                             .arg(rep.std_rot_deg.z(), 0, 'f', 3)
                             .arg(1000 * rep.std_trans_m.x(), 0, 'f', 1).arg(1000 * rep.std_trans_m.y(), 0, 'f', 1)
                             .arg(1000 * rep.std_trans_m.z(), 0, 'f', 1)
                             .arg(1000 * rep.point_to_plane_rms_m, 0, 'f', 1)
                             .arg(1000 * rep.holdout_rms_m, 0, 'f', 1)
                             .arg(rep.views_used)
                             .arg(r->stream.views.size())
                             .arg(rep.converged ? QString() : tr("; NOT converged"));
          text += tr("\nnominal      %1  (change %2 deg, %3 mm)")
                      .arg(poseText(r->initial))
                      .arg(rotationErrorDeg(rep.T_cam_lidar, r->initial), 0, 'f', 3)
                      .arg(1000 * translationError(rep.T_cam_lidar, r->initial), 0, 'f', 1);
          if (r->has_truth)
            text += tr("\nvs truth     rot %1 deg, trans %2 mm (simulated session)")
                        .arg(rotationErrorDeg(rep.T_cam_lidar, r->truth), 0, 'f', 3)
                        .arg(1000 * translationError(rep.T_cam_lidar, r->truth), 0, 'f', 1);
          self->result_->setText(text);
          self->gauge_->setCondition(rep.condition, 8.0, 40.0);
          std::vector<Vec3> normals;
          for (const auto& o : r->observations) normals.push_back(o.cam_plane.normal);
          const std::string advice = missingTiltAdvice(normals);
          QString adv = tr("Condition %1: ").arg(rep.condition, 0, 'f', 2) +
                        (advice.empty() ? tr("the poses span every tilt.") : QString::fromStdString(advice));
          for (const auto& w : rep.warnings) adv += "\n" + tr("warning: %1").arg(QString::fromStdString(w));
          self->advice_->setText(adv);
          self->views_->setRowCount(int(r->observations.size()));
          for (int i = 0; i < int(r->observations.size()); ++i) {
            const auto& o = r->observations[std::size_t(i)];
            const QStringList cells{QString::fromStdString(o.source), QString::number(o.lidar_points.size()),
                                    QString::number(o.rings), QString::number(1000 * o.plane_fit_rms_m, 'f', 1)};
            for (int c = 0; c < 4; ++c) self->views_->setItem(i, c, new QTableWidgetItem(cells[c]));
          }
          for (const auto& x : r->rejected)
            self->rejected_->addItem(QString::fromStdString(x.source + ": " + x.reason));
          if (!r->observations.empty()) self->views_->setCurrentCell(0, 0);
          self->status_->setText(tr("Solved from %1 poses.").arg(rep.views_used));
          emit self->completeChanged();
          emit calibWizard(self)->workFinished(CalibWizard::kExtrinsicsPage, true, self->status_->text());
        };
      },
      [self](const QString& msg) {
        if (!self) return;
        calibState(self).extrinsics.reset();
        self->status_->setText(tr("Cannot compute the extrinsics: %1").arg(msg));
        self->status_->setStyleSheet("color: #b00;");
        self->cancel_->setText(tr("Run again"));
        self->progress_->setRange(0, 1);
        self->progress_->setValue(0);
        // Parallel boards: name the missing tilt from what the camera saw.
        emit self->completeChanged();
        emit calibWizard(self)->workFinished(CalibWizard::kExtrinsicsPage, false, msg);
      });
  emit completeChanged();
}

void CalibExtrinsicsPage::showPose(int row) {
  const CalibState& st = calibState(this);
  if (!st.extrinsics || row < 0 || row >= int(st.extrinsics->observations.size())) return;
  const PlaneObservation& o = st.extrinsics->observations[std::size_t(row)];
  const SE3 T_board_lidar = o.T_cam_board.inverse() * st.extrinsics->report.T_cam_lidar;
  const Vec3 centre(0.5 * (st.board.cols - 1) * st.board.square_m, 0.5 * (st.board.rows - 1) * st.board.square_m, 0);
  std::vector<std::array<double, 4>> pts;
  for (const auto& p : o.lidar_points) {
    const Vec3 q = T_board_lidar * p - centre;
    pts.push_back({q.x(), q.y(), double(std::lround(q.y() * 20)), q.z()});
  }
  // In 3D, in the LiDAR frame: the points and the plane fitted to them, drawn as the plate (the camera's
  // board outline put on that plane).
  std::vector<std::array<double, 3>> cloud, plate;
  for (const auto& p : o.lidar_points) cloud.push_back({p.x(), p.y(), p.z()});
  const SE3 T_lidar_board = st.extrinsics->report.T_cam_lidar.inverse() * o.T_cam_board;
  const Vec3 n = o.lidar_plane.normal;
  for (const auto& c : st.board.outline()) {
    const Vec3 q = T_lidar_board * c;
    const Vec3 on = q - n * o.lidar_plane.distance(q);
    plate.push_back({on.x(), on.y(), on.z()});
  }
  cloud_->setScene(std::move(cloud), {n.x(), n.y(), n.z(), o.lidar_plane.d}, std::move(plate),
                   tr("%1 in the LiDAR frame, plane fit %2 mm").arg(QString::fromStdString(o.source)).arg(1000 * o.plane_fit_rms_m, 0, 'f', 1));
  plane_->setPoints(std::move(pts), st.board.plateWidth(), st.board.plateHeight(),
                    tr("%1: %2 points on %3 rings, plane fit %4 mm")
                        .arg(QString::fromStdString(o.source))
                        .arg(o.lidar_points.size())
                        .arg(o.rings)
                        .arg(1000 * o.plane_fit_rms_m, 0, 'f', 1));
}

}  // namespace thermomap::gui
