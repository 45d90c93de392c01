#include "thermomap/gui/pick_panel.h"

#include <QPainter>
#include <QVBoxLayout>
#include <cmath>
#include <cstring>
#include <exception>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_store.h"

namespace thermomap::gui {

namespace {
constexpr int kThumbWidth = 240;
}

QString describePick(const PickResult& p) {
  if (!p.hit) return QObject::tr("Nothing under the cursor");
  QString s = QStringLiteral("%1 %2 %3 m").arg(p.xyz.x(), 0, 'f', 3).arg(p.xyz.y(), 0, 'f', 3).arg(p.xyz.z(), 0, 'f', 3);
  s += std::isfinite(p.temp_k) ? QStringLiteral(" \u00b7 %1 \u00b0C").arg(p.temp_k - kZeroCelsiusK, 0, 'f', 2)
                               : QObject::tr(" \u00b7 no temperature");
  if (p.views > 0) s += QObject::tr(" \u00b7 %n view(s)", "", p.views);
  if (std::isfinite(p.path_distance_m)) s += QObject::tr(" \u00b7 %1 m from the path").arg(p.path_distance_m, 0, 'f', 2);
  s += p.on_mesh ? QObject::tr(" (mesh)") : QObject::tr(" (cloud)");
  return s;
}

QString describeMeasure(const PickResult& a, const PickResult& b) {
  QString s = QObject::tr("\u0394 %1 m").arg((b.xyz - a.xyz).norm(), 0, 'f', 3);
  if (std::isfinite(a.temp_k) && std::isfinite(b.temp_k))
    s += QObject::tr(" \u00b7 \u0394T %1 K").arg(b.temp_k - a.temp_k, 0, 'f', 2);
  return s;
}

struct PickPanel::Store {
  std::unique_ptr<MapStore> store;
  std::optional<RigCalibration> calib;
  std::vector<std::int64_t> ids;
  std::vector<TimedPose> poses;
};

PickPanel::PickPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("PickPanel");
  auto* l = new QVBoxLayout(this);
  text_ = new QLabel(tr("Click the map to read a point; click again to measure."), this);
  text_->setObjectName("pickText");
  text_->setWordWrap(true);
  text_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  image_ = new QLabel(this);
  image_->setObjectName("pickThumbnail");
  image_->setMinimumSize(kThumbWidth, kThumbWidth * 4 / 5);
  image_->setAlignment(Qt::AlignCenter);
  l->addWidget(text_);
  l->addWidget(image_);
  l->addStretch(1);
}

PickPanel::~PickPanel() = default;

void PickPanel::setMapStore(const QString& path) {
  store_.reset();
  thumb_kf_ = -1;
  thumb_px_.reset();
  image_->clear();
  if (path.isEmpty()) return;
  try {
    auto s = std::make_unique<Store>();
    s->store = std::make_unique<MapStore>(MapStore::open(path.toStdString()));
    s->calib = s->store->calibration();
    s->ids = s->store->keyframeIds();
    s->poses = s->store->keyframePoses();
    if (s->ids.size() == s->poses.size()) store_ = std::move(s);
  } catch (const std::exception& e) {
    text_->setText(tr("Keyframe thumbnails unavailable: %1").arg(QString::fromStdString(e.what())));
  }
}

void PickPanel::showPick(const PickResult& p) {
  text_->setText(describePick(p));
  if (p.hit) showThumbnail(p);
}

void PickPanel::showMeasure(const PickResult& a, const PickResult& b) {
  text_->setText(QStringLiteral("A: %1\nB: %2\n%3").arg(describePick(a), describePick(b), describeMeasure(a, b)));
}

void PickPanel::showThumbnail(const PickResult& p) {
  thumb_kf_ = -1;
  thumb_px_.reset();
  thumb_ = QImage();
  image_->clear();
  if (!store_ || !store_->calib) return;
  const PinholeRadTan& cam = store_->calib->camera;
  // The face's texturing keyframe; else the nearest keyframe whose image holds the point.
  std::int64_t best = -1;
  std::optional<Eigen::Vector2d> best_px;
  double best_d = 1e18;
  for (std::size_t i = 0; i < store_->ids.size(); ++i) {
    const Eigen::Vector3d pc = store_->poses[i].T_world_cam.inverse() * p.xyz;
    const auto px = cam.project(pc, 0.2);
    if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height) continue;
    const bool textured = p.keyframe >= 0 && store_->ids[i] == p.keyframe;
    const double d = textured ? -1.0 : pc.norm();
    if (d < best_d) best_d = d, best = store_->ids[i], best_px = px;
  }
  if (best < 0) return;
  try {
    const KeyframeData kf = store_->store->readKeyframe(best, true);
    const ThermalFrame& f = kf.frame;
    if (f.empty()) return;
    std::vector<float> k(f.counts.size());
    store_->calib->radiometry.countsToKelvin(f.counts.data(), k.data(), k.size());
    const ColorScale s = ColorScale::fromQuantiles(Colormap::Iron, k.data(), k.size());
    QImage img(f.width, f.height, QImage::Format_RGB888);
    std::vector<Rgb8> row(std::size_t(f.width));
    for (int y = 0; y < f.height; ++y) {
      s.map(k.data() + std::size_t(y) * std::size_t(f.width), std::size_t(f.width), row.data());
      std::memcpy(img.scanLine(y), row.data(), std::size_t(f.width) * 3);
    }
    const double scale = double(kThumbWidth) / f.width;
    thumb_ = img.scaledToWidth(kThumbWidth, Qt::SmoothTransformation);
    const QPointF m(best_px->x() * scale * f.width / cam.width, best_px->y() * scale * f.height / cam.height);
    QPainter painter(&thumb_);
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(QPen(Qt::black, 3));
    painter.drawEllipse(m, 6, 6);
    painter.setPen(QPen(Qt::cyan, 1.5));
    painter.drawEllipse(m, 6, 6);
    painter.drawLine(m - QPointF(10, 0), m - QPointF(3, 0));
    painter.drawLine(m + QPointF(3, 0), m + QPointF(10, 0));
    painter.end();
    thumb_kf_ = best;
    thumb_px_ = QPointF(best_px->x(), best_px->y());
    image_->setPixmap(QPixmap::fromImage(thumb_));
    image_->setToolTip(tr("Keyframe %1, pixel (%2, %3)").arg(best).arg(best_px->x(), 0, 'f', 1).arg(best_px->y(), 0, 'f', 1));
  } catch (const std::exception& e) {
    image_->setText(tr("Cannot read keyframe %1: %2").arg(best).arg(QString::fromStdString(e.what())));
  }
}

}  // namespace thermomap::gui
