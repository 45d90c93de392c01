// Verification: the LiDAR sweep of a still board pose projected on its thermal frame with the new calibration
// beside the old one (the session's calibration.yaml before the wizard), and the edge-alignment score of each
// (core/calib edge_alignment.h: higher when LiDAR depth edges fall on thermal edges).
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPointer>
#include <QVBoxLayout>

#include "calib_pages.h"
#include "thermomap/calib/edge_alignment.h"
#include "thermomap/gui/thermal_image.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"

namespace thermomap::gui {

namespace {
// The sweep points projected (depth-coloured squares) on the grey frame.
QImage projectOnFrame(const QImage& gray, const std::vector<LidarPoint>& sweep, const PinholeRadTan& cam,
                      const SE3& T, int* in_image) {
  QImage img = gray.convertToFormat(QImage::Format_RGB32);
  QPainter p(&img);
  p.setPen(Qt::NoPen);
  int n = 0;
  for (const auto& q : sweep) {
    const Vec3 c = T * Vec3(q.x, q.y, q.z);
    const auto uv = cam.project(c, 0.3);
    if (!uv || !cam.inImage(*uv)) continue;
    ++n;
    p.setBrush(QColor::fromRgb(overlayColorFor(float(c.z()), {1.5f, 8.0f})));
    p.drawRect(QRectF(uv->x() - 1, uv->y() - 1, 2.5, 2.5));
  }
  if (in_image) *in_image = n;
  return img;
}
}  // namespace

CalibVerifyPage::CalibVerifyPage(QWidget* parent) : QWizardPage(parent), job_(this) {
  setObjectName("CalibVerifyPage");
  setTitle(tr("Verify: LiDAR on the thermal frame, new calibration beside the old one"));
  setSubTitle(tr("The LiDAR's depth edges should fall on the thermal edges (the board's outline, objects)."));
  auto* lay = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  top->addWidget(new QLabel(tr("Pose"), this));
  frame_ = new QComboBox(this);
  frame_->setObjectName("VerifyFrame");
  top->addWidget(frame_, 1);
  lay->addLayout(top);
  auto* views = new QHBoxLayout;
  new_view_ = new ImageCanvas(this);
  new_view_->setObjectName("VerifyNew");
  old_view_ = new ImageCanvas(this);
  old_view_->setObjectName("VerifyOld");
  views->addWidget(new_view_);
  views->addWidget(old_view_);
  lay->addLayout(views, 1);
  scores_ = new QLabel(this);
  scores_->setObjectName("EdgeScores");
  scores_->setStyleSheet("font-size: 12pt;");
  scores_->setWordWrap(true);
  lay->addWidget(scores_);
  status_ = new QLabel(this);
  status_->setObjectName("VerifyStatus");
  status_->setWordWrap(true);
  lay->addWidget(status_);
  connect(frame_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, &CalibVerifyPage::render);
}

void CalibVerifyPage::initializePage() {
  const CalibState& st = calibState(this);
  frame_->blockSignals(true);
  frame_->clear();
  if (st.extrinsics)
    for (const auto& o : st.extrinsics->observations) frame_->addItem(QString::fromStdString(o.source));
  frame_->blockSignals(false);
  new_score_ = old_score_ = 0;
  render(frame_->count() > 0 ? frame_->count() / 2 : -1);
  if (frame_->count() > 0) {
    frame_->blockSignals(true);
    frame_->setCurrentIndex(frame_->count() / 2);
    frame_->blockSignals(false);
  }
}

void CalibVerifyPage::render(int index) {
  const CalibState& st = calibState(this);
  if (!st.extrinsics || !st.intrinsics || index < 0 || index >= int(st.extrinsics->observations.size())) return;
  const PlaneObservation& o = st.extrinsics->observations[std::size_t(index)];
  const BoardView& v = st.extrinsics->stream.views[o.view];
  const std::string dir = st.path.toStdString();
  const PinholeRadTan cam_new = st.intrinsics->camera;
  const SE3 T_new = st.extrinsics->report.T_cam_lidar;
  const bool have_old = st.previous.has_value();
  const PinholeRadTan cam_old = have_old ? st.previous->camera : cam_new;
  const SE3 T_old = have_old ? st.previous->T_cam_lidar : st.extrinsics->initial;
  const std::uint64_t frame_index = v.frame_index;
  status_->setText(tr("Projecting %1...").arg(QString::fromStdString(o.source)));
  QPointer<CalibVerifyPage> self(this);
  job_.start(
      [=](const CalibJob::Token& cancelled) -> CalibJob::Continuation {
        const SessionReader session(dir);
        const ThermalFrame f = session.readFrame(frame_index);
        const double rate = session.info().lidar_rate_hz > 0 ? session.info().lidar_rate_hz : 10.0;
        const std::int64_t off = std::int64_t(std::llround(session.calibration().time_offset_s * 1e9));
        const std::int64_t t1 = f.stamp_ns + off, t0 = t1 - std::int64_t(1e9 / rate);
        std::vector<LidarPoint> sweep;
        PcapLidarReader reader(session.lidarPcapPath());
        LidarScan scan;
        while (!cancelled && reader.nextScan(scan)) {
          if (scan.stamp_ns > t1) break;
          if (scan.end_stamp_ns < t0) continue;
          for (const auto& p : scan.points)
            if (p.stamp_ns >= t0 && p.stamp_ns <= t1) sweep.push_back(p);
        }
        const GrayImage g = GrayImage::fromFrame(f);
        const QImage gray = calibGrayImage(g);
        const std::vector<float> edges = thermalEdgeMap(g);
        const std::vector<Vec3> depth_edges = lidarDepthEdges(sweep);
        int n_new = 0, n_old = 0;
        const QImage a = projectOnFrame(gray, sweep, cam_new, T_new, &n_new);
        const QImage b = projectOnFrame(gray, sweep, cam_old, T_old, &n_old);
        const EdgeAlignment sn = edgeAlignmentScore(edges, g.width, g.height, depth_edges, std::size_t(n_new), cam_new, T_new);
        const EdgeAlignment so = edgeAlignmentScore(edges, g.width, g.height, depth_edges, std::size_t(n_old), cam_old, T_old);
        const std::size_t npts = sweep.size();
        return [self, a, b, sn, so, npts, have_old] {
          if (!self) return;
          self->new_view_->setImage(a);
          self->old_view_->setImage(b);
          self->new_view_->setCaption(tr("new calibration: edge score %1").arg(sn.score, 0, 'f', 2));
          self->old_view_->setCaption((have_old ? tr("before (session's calibration.yaml): edge score %1")
                                                : tr("nominal start: edge score %1"))
                                          .arg(so.score, 0, 'f', 2));
          self->new_score_ = sn.score;
          self->old_score_ = so.score;
          CalibState& st = calibState(self);
          st.edge_new = sn.score;
          st.edge_old = so.score;
          st.verify_new = a;
          st.verify_old = b;
          self->scores_->setText(tr("Edge alignment (1 = chance, higher is better): new %1, before %2, over %3 LiDAR "
                                    "depth-edge points (%4 points in the sweep).")
                                     .arg(sn.score, 0, 'f', 2)
                                     .arg(so.score, 0, 'f', 2)
                                     .arg(sn.projected_edges)
                                     .arg(npts));
          self->status_->clear();
          emit calibWizard(self)->workFinished(CalibWizard::kVerifyPage, true, self->scores_->text());
        };
      },
      [self](const QString& msg) {
        if (!self) return;
        self->status_->setText(tr("Cannot verify: %1").arg(msg));
        emit calibWizard(self)->workFinished(CalibWizard::kVerifyPage, false, msg);
      });
}

}  // namespace thermomap::gui
