// The report's figures: plan view, perspective view (both with the anomalies numbered) and the temperature
// histogram, painted with QPainter.
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

#include "thermomap/mapping/colormap.h"
#include "thermomap/plot/axes.h"
#include "thermomap/report/survey_report.h"

namespace thermomap::report {

namespace {

ColorScale mapScale(const SurveyData& d) {
  return ColorScale::fromQuantiles(Colormap::Iron, d.map_temp_k.data(), d.map_temp_k.size(), 0.02, 0.98);
}

QColor qcolor(const Rgb8& c) { return QColor(c.r, c.g, c.b); }

// Plan axes: e1, e2 horizontal, up; the world's x, y when the map is z-up.
struct PlanFrame {
  Eigen::Vector3d e1, e2, up;
  explicit PlanFrame(const Eigen::Vector3d& u) : up(u.normalized()) {
    const Eigen::Vector3d ref = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (ref - up * up.dot(ref)).normalized();
    e2 = up.cross(e1);
  }
  double x(const Eigen::Vector3d& p) const { return p.dot(e1); }
  double y(const Eigen::Vector3d& p) const { return p.dot(e2); }
  double h(const Eigen::Vector3d& p) const { return p.dot(up); }
};

// A numbered marker: white disc, red (hot) or blue (cold) ring, the number in black.
void marker(QPainter& p, const QPointF& at, const inspect::Anomaly& a, double r) {
  p.setPen(QPen(a.hot ? QColor(220, 30, 30) : QColor(30, 90, 230), std::max(2.0, r / 4)));
  p.setBrush(Qt::white);
  p.drawEllipse(at, r, r);
  QFont f = p.font();
  f.setPixelSize(int(r * 1.1));
  f.setBold(true);
  p.setFont(f);
  p.setPen(Qt::black);
  p.drawText(QRectF(at.x() - 2 * r, at.y() - r, 4 * r, 2 * r), Qt::AlignCenter, QString::number(a.id));
}

void colourBar(QPainter& p, const ColorScale& s, const QRectF& r) {
  const ColormapTable& t = colormapTable(s.colormap);
  for (int i = 0; i < int(r.width()); ++i) {
    const int k = std::clamp(int(255.0 * i / std::max(1.0, r.width() - 1)), 0, 255);
    p.setPen(qcolor(t[std::size_t(k)]));
    p.drawLine(QPointF(r.left() + i, r.top()), QPointF(r.left() + i, r.bottom()));
  }
  p.setPen(Qt::black);
  p.setBrush(Qt::NoBrush);
  p.drawRect(r);
  QFont f = p.font();
  f.setPixelSize(13);
  f.setBold(false);
  p.setFont(f);
  p.drawText(QRectF(r.left() - 80, r.top(), 75, r.height()), Qt::AlignRight | Qt::AlignVCenter,
             QString::asprintf("%.1f °C", s.lo_k - kZeroCelsiusK));
  p.drawText(QRectF(r.right() + 5, r.top(), 80, r.height()), Qt::AlignLeft | Qt::AlignVCenter,
             QString::asprintf("%.1f °C", s.hi_k - kZeroCelsiusK));
}

}  // namespace

QImage renderPlanView(const SurveyData& d, QSize size) {
  QImage img(size, QImage::Format_RGB32);
  img.fill(QColor(245, 245, 245));
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);
  if (d.map_xyz.empty()) return img;
  const ColorScale s = mapScale(d);
  const PlanFrame fr(d.up);
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (std::size_t i = 0; i < d.map_xyz.size(); ++i) {
    if (!std::isfinite(d.map_temp_k[i])) continue;
    const Eigen::Vector3d q = d.map_xyz[i].cast<double>();
    x0 = std::min(x0, fr.x(q));
    x1 = std::max(x1, fr.x(q));
    y0 = std::min(y0, fr.y(q));
    y1 = std::max(y1, fr.y(q));
  }
  if (x0 > x1) return img;
  const QRectF area(20, 20, size.width() - 40, size.height() - 80);
  const double sc = std::min(area.width() / std::max(1e-3, x1 - x0), area.height() / std::max(1e-3, y1 - y0));
  const double ox = area.center().x() - sc * 0.5 * (x0 + x1), oy = area.center().y() + sc * 0.5 * (y0 + y1);
  auto px = [&](const Eigen::Vector3d& q) { return QPointF(ox + sc * fr.x(q), oy - sc * fr.y(q)); };
  // An architect's plan: cut 0.5 m above the path (ceilings and roofs left out), lowest first so walls
  // cover the floor they stand on.
  double cut = -1e30;
  for (const auto& t : d.trajectory) cut = std::max(cut, fr.h(t) + 0.5);
  if (d.trajectory.empty()) cut = 1e30;
  std::vector<std::uint32_t> order;
  for (std::uint32_t i = 0; i < d.map_xyz.size(); ++i)
    if (std::isfinite(d.map_temp_k[i]) && fr.h(d.map_xyz[i].cast<double>()) <= cut) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return fr.h(d.map_xyz[a].cast<double>()) < fr.h(d.map_xyz[b].cast<double>());
  });
  const double dot = std::clamp(sc * 0.08, 1.0, 4.0);
  p.setPen(Qt::NoPen);
  for (std::uint32_t i : order) {
    p.setBrush(qcolor(s.map(d.map_temp_k[i])));
    const QPointF q = px(d.map_xyz[i].cast<double>());
    p.drawRect(QRectF(q.x() - dot / 2, q.y() - dot / 2, dot, dot));
  }
  if (d.trajectory.size() > 1) {
    QPainterPath path(px(d.trajectory[0]));
    for (const auto& t : d.trajectory) path.lineTo(px(t));
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(QColor(40, 200, 60), 2));
    p.drawPath(path);
  }
  for (const auto& a : d.anomalies) marker(p, px(a.anomaly.centroid), a.anomaly, 11);
  // Scale bar: a round length near a fifth of the width.
  const double want = area.width() / 5 / sc;
  const double mag = std::pow(10.0, std::floor(std::log10(want)));
  const double len = want / mag >= 5 ? 5 * mag : want / mag >= 2 ? 2 * mag : mag;
  const QPointF b0(30, size.height() - 30), b1(30 + len * sc, size.height() - 30);
  p.setPen(QPen(Qt::black, 3));
  p.drawLine(b0, b1);
  QFont f = p.font();
  f.setPixelSize(13);
  p.setFont(f);
  p.drawText(QRectF(b0.x(), b0.y() - 24, 200, 20), Qt::AlignLeft, QString("%1 m").arg(len));
  colourBar(p, s, QRectF(size.width() - 330, size.height() - 40, 220, 16));
  return img;
}

QImage renderPerspectiveView(const SurveyData& d, QSize size) {
  QImage img(size, QImage::Format_RGB32);
  img.fill(QColor(245, 245, 245));
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);
  if (d.map_xyz.empty()) return img;
  const ColorScale s = mapScale(d);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  std::size_t n = 0;
  for (std::size_t i = 0; i < d.map_xyz.size(); ++i)
    if (std::isfinite(d.map_temp_k[i])) {
      lo = lo.cwiseMin(d.map_xyz[i].cast<double>());
      hi = hi.cwiseMax(d.map_xyz[i].cast<double>());
      ++n;
    }
  if (n == 0) return img;
  // Seen from the south-west, 35 degrees above the horizon, the whole map in a 50 degree view.
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(1.0, 0.5 * (hi - lo).norm());
  const double az = 225.0 * M_PI / 180, el = 35.0 * M_PI / 180;
  const PlanFrame fr(d.up);
  const Eigen::Vector3d dir = std::cos(el) * (std::cos(az) * fr.e1 + std::sin(az) * fr.e2) + std::sin(el) * fr.up;
  const double f = 0.5 * size.width() / std::tan(25.0 * M_PI / 180);
  const Eigen::Vector3d eye = centre + dir * (radius / std::sin(25.0 * M_PI / 180));
  const Eigen::Vector3d fwd = (centre - eye).normalized();
  const Eigen::Vector3d right = fwd.cross(fr.up).normalized();
  const Eigen::Vector3d up = right.cross(fwd);
  struct Px {
    float depth;
    QPointF at;
    QRgb c;
  };
  std::vector<Px> pts;
  pts.reserve(n);
  auto project = [&](const Eigen::Vector3d& x, double* depth) {
    const Eigen::Vector3d q = x - eye;
    *depth = q.dot(fwd);
    return QPointF(0.5 * size.width() + f * q.dot(right) / *depth, 0.5 * size.height() - f * q.dot(up) / *depth);
  };
  for (std::size_t i = 0; i < d.map_xyz.size(); ++i) {
    if (!std::isfinite(d.map_temp_k[i])) continue;
    double z;
    const QPointF at = project(d.map_xyz[i].cast<double>(), &z);
    if (z <= 0.1) continue;
    pts.push_back({float(z), at, qcolor(s.map(d.map_temp_k[i])).rgb()});
  }
  std::sort(pts.begin(), pts.end(), [](const Px& a, const Px& b) { return a.depth > b.depth; });  // far first
  const double dot = std::clamp(f * 0.06 / (radius * 2), 1.0, 3.0);
  p.setPen(Qt::NoPen);
  for (const auto& q : pts) {
    p.setBrush(QColor(q.c));
    p.drawRect(QRectF(q.at.x() - dot / 2, q.at.y() - dot / 2, dot, dot));
  }
  for (const auto& a : d.anomalies) {
    double z;
    const QPointF at = project(a.anomaly.centroid, &z);
    if (z > 0.1) marker(p, at, a.anomaly, 10);
  }
  colourBar(p, s, QRectF(size.width() - 330, size.height() - 40, 220, 16));
  return img;
}

QImage renderTemperatureHistogram(const SurveyData& d, QSize size) {
  QImage img(size, QImage::Format_RGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  std::vector<float> t;
  for (float k : d.map_temp_k)
    if (std::isfinite(k)) t.push_back(k);
  if (t.empty()) return img;
  std::sort(t.begin(), t.end());
  const double lo = t[std::size_t(0.005 * (t.size() - 1))], hi = std::max(lo + 0.5, double(t[std::size_t(0.995 * (t.size() - 1))]));
  const int bins = 60;
  std::vector<std::size_t> h(bins, 0);
  for (float k : t) {
    const int b = int((k - lo) / (hi - lo) * bins);
    if (b >= 0 && b < bins) ++h[std::size_t(b)];
  }
  const ColorScale s = mapScale(d);
  QFont f = p.font();
  f.setPixelSize(13);
  p.setFont(f);
  p.setRenderHint(QPainter::Antialiasing, true);
  plot::paintHistogram(
      p, QRectF(80, 20, size.width() - 100, size.height() - 70), h, lo, hi, [&](double k) { return qcolor(s.map(k)); },
      [](double k) { return k - kZeroCelsiusK; }, QString("temperature (°C) of %1 map points").arg(t.size()), "points");
  return img;
}

}  // namespace thermomap::report
