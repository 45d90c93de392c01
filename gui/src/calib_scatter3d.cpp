#include "calib_scatter3d.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

namespace thermomap::gui {

BoardScatter3D::BoardScatter3D(QWidget* parent) : QWidget(parent) {
  setMinimumSize(220, 160);
  setToolTip(tr("Drag to turn the view"));
}

void BoardScatter3D::setScene(std::vector<std::array<double, 3>> points, std::array<double, 4> plane,
                              std::vector<std::array<double, 3>> plate, const QString& caption) {
  pts_ = std::move(points);
  plane_ = plane;
  plate_ = std::move(plate);
  caption_ = caption;
  if (!turned_ && !pts_.empty()) {
    // Seen from the LiDAR's side, 40 degrees to its left and 20 above: the plate oblique, its points on it.
    double cx = 0, cy = 0, cz = 0;
    for (const auto& q : pts_) {
      cx += q[0];
      cy += q[1];
      cz += q[2];
    }
    azimuth_deg_ = std::atan2(cy, cx) * 180 / M_PI + 40;
    elevation_deg_ = std::atan2(cz, std::hypot(cx, cy)) * 180 / M_PI + 20;
  }
  update();
}

void BoardScatter3D::mousePressEvent(QMouseEvent* e) { drag_ = e->pos(); }

void BoardScatter3D::mouseMoveEvent(QMouseEvent* e) {
  const QPoint d = e->pos() - drag_;
  turned_ = true;  // the user's view is kept for the next pose
  drag_ = e->pos();
  azimuth_deg_ -= 0.5 * d.x();
  elevation_deg_ = std::clamp(elevation_deg_ + 0.5 * d.y(), -89.0, 89.0);
  update();
}

void BoardScatter3D::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 24, 30));
  p.setRenderHint(QPainter::Antialiasing);
  if (pts_.empty()) {
    p.setPen(QColor(170, 170, 170));
    p.drawText(rect(), Qt::AlignCenter, tr("select a pose"));
    return;
  }
  // Orthographic camera about the centre of the points: azimuth about the LiDAR's z (up), then elevation.
  std::array<double, 3> c{0, 0, 0};
  for (const auto& q : pts_)
    for (int k = 0; k < 3; ++k) c[std::size_t(k)] += q[std::size_t(k)] / double(pts_.size());
  const double az = azimuth_deg_ * M_PI / 180, el = elevation_deg_ * M_PI / 180;
  auto view = [&](const std::array<double, 3>& q) {  // -> (right, up, depth)
    const double x = q[0] - c[0], y = q[1] - c[1], z = q[2] - c[2];
    const double r = -std::sin(az) * x + std::cos(az) * y;
    const double f = std::cos(az) * x + std::sin(az) * y;
    return std::array<double, 3>{r, std::cos(el) * z - std::sin(el) * f, std::cos(el) * f + std::sin(el) * z};
  };
  double extent = 0.1;
  for (const auto& q : pts_) {
    const auto v = view(q);
    extent = std::max({extent, std::abs(v[0]), std::abs(v[1])});
  }
  for (const auto& q : plate_) {
    const auto v = view(q);
    extent = std::max({extent, std::abs(v[0]), std::abs(v[1])});
  }
  const QRectF area = QRectF(rect()).adjusted(8, 8, -8, -26);
  const double s = 0.5 * std::min(area.width(), area.height()) / (1.1 * extent);
  auto screen = [&](const std::array<double, 3>& v) { return QPointF(area.center().x() + s * v[0], area.center().y() - s * v[1]); };

  // The fitted plane as the plate.
  if (plate_.size() >= 3) {
    QPolygonF poly;
    for (const auto& q : plate_) poly << screen(view(q));
    p.setPen(QPen(QColor(120, 200, 255), 1.5));
    p.setBrush(QColor(80, 150, 230, 60));
    p.drawPolygon(poly);
  }
  // The LiDAR's axes (x red, y green, z blue), 0.2 m, drawn at the bottom left.
  const QPointF o(area.left() + 26, area.bottom() - 6);
  const std::array<std::array<double, 3>, 3> axes{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const QColor axis_col[3] = {QColor(230, 70, 70), QColor(70, 200, 70), QColor(80, 120, 255)};
  for (int k = 0; k < 3; ++k) {
    const auto a = axes[std::size_t(k)];
    const auto v0 = view(c), v1 = view({c[0] + a[0], c[1] + a[1], c[2] + a[2]});
    p.setPen(QPen(axis_col[k], 2));
    p.drawLine(o, o + 20 * QPointF(v1[0] - v0[0], -(v1[1] - v0[1])));
  }
  // Points far to near, coloured by their distance to the plane (blue -2 cm .. white 0 .. red +2 cm).
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(pts_.size());
  for (std::size_t i = 0; i < pts_.size(); ++i) order.emplace_back(-view(pts_[i])[2], i);
  std::sort(order.begin(), order.end());
  p.setPen(Qt::NoPen);
  for (const auto& [depth, i] : order) {
    (void)depth;
    const auto& q = pts_[i];
    const double dist = plane_[0] * q[0] + plane_[1] * q[1] + plane_[2] * q[2] + plane_[3];
    const double t = std::clamp(dist / 0.02, -1.0, 1.0);
    const QColor col = t >= 0 ? QColor(255, int(255 * (1 - t)), int(255 * (1 - t))) : QColor(int(255 * (1 + t)), int(255 * (1 + t)), 255);
    p.setBrush(col);
    p.drawEllipse(screen(view(q)), 2.2, 2.2);
  }
  p.setPen(Qt::white);
  p.drawText(QRectF(4, height() - 20, width() - 8, 18), Qt::AlignLeft | Qt::AlignVCenter, caption_);
}

}  // namespace thermomap::gui
