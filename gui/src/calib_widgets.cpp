#include "calib_widgets.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

#include "thermomap/calib/chessboard.h"

namespace thermomap::gui {

QImage calibGrayImage(const GrayImage& image) {
  if (image.empty()) return {};
  const std::vector<std::uint8_t> g = stretchTo8Bit(image, 1.0, 99.0);
  QImage img(image.width, image.height, QImage::Format_Grayscale8);
  for (int y = 0; y < image.height; ++y)
    std::copy(g.begin() + std::ptrdiff_t(y) * image.width, g.begin() + std::ptrdiff_t(y + 1) * image.width,
              img.scanLine(y));
  return img.convertToFormat(QImage::Format_RGB32);
}

namespace {
// Where an image of size `img` is drawn inside `area` (aspect kept, centred).
QRectF fitRect(QSizeF img, QRectF area) {
  if (img.isEmpty()) return area;
  const double s = std::min(area.width() / img.width(), area.height() / img.height());
  const QSizeF sz(img.width() * s, img.height() * s);
  return QRectF(area.center().x() - sz.width() / 2, area.center().y() - sz.height() / 2, sz.width(), sz.height());
}

QColor heatColour(double t) {  // 0..1 -> dark blue .. yellow
  t = std::clamp(t, 0.0, 1.0);
  return QColor::fromHsvF(0.66 - 0.5 * t, 0.9, 0.35 + 0.65 * t);
}
}  // namespace

ImageCanvas::ImageCanvas(QWidget* parent) : QWidget(parent) {
  setMinimumSize(240, 180);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void ImageCanvas::setImage(const QImage& image) {
  image_ = image;
  update();
}

void ImageCanvas::setOverlays(std::vector<Points> points, std::vector<Lines> lines, std::vector<Polygon> polygons) {
  points_ = std::move(points);
  lines_ = std::move(lines);
  polygons_ = std::move(polygons);
  update();
}

void ImageCanvas::setCaption(const QString& text) {
  caption_ = text;
  update();
}

void ImageCanvas::setHeatMap(const CoverageGrid* grid) {
  show_heat_ = grid != nullptr;
  if (grid) heat_ = *grid;
  update();
}

void ImageCanvas::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(30, 30, 30));
  const QRectF r = fitRect(image_.size(), QRectF(rect()).adjusted(2, 2, -2, caption_.isEmpty() ? -2 : -20));
  if (!image_.isNull()) p.drawImage(r, image_);
  const double s = image_.isNull() ? 1.0 : r.width() / image_.width();
  auto map = [&](const QPointF& q) { return QPointF(r.left() + (q.x() + 0.5) * s, r.top() + (q.y() + 0.5) * s); };
  p.setRenderHint(QPainter::Antialiasing);
  if (show_heat_ && heat_.cols > 0) {
    const int mx = std::max(1, heat_.maxCount());
    const double cw = r.width() / heat_.cols, ch = r.height() / heat_.rows;
    for (int y = 0; y < heat_.rows; ++y)
      for (int x = 0; x < heat_.cols; ++x) {
        const int c = heat_.at(x, y);
        if (!c) continue;
        QColor col = heatColour(double(c) / mx);
        col.setAlpha(90);
        p.fillRect(QRectF(r.left() + x * cw, r.top() + y * ch, cw, ch), col);
      }
  }
  for (const auto& poly : polygons_) {
    QPolygonF q;
    for (const auto& pt : poly.poly) q << map(pt);
    QPen pen(poly.colour, 2.5);
    if (poly.dashed) pen.setStyle(Qt::DashLine);
    p.setPen(pen);
    QColor fill = poly.colour;
    fill.setAlpha(40);
    p.setBrush(fill);
    p.drawPolygon(q);
  }
  p.setBrush(Qt::NoBrush);
  for (const auto& l : lines_) {
    p.setPen(QPen(l.colour, l.width));
    for (const auto& ln : l.lines) p.drawLine(map(ln.p1()), map(ln.p2()));
  }
  for (const auto& pts : points_) {
    p.setPen(QPen(pts.colour, 1.2));
    for (const auto& pt : pts.pts) p.drawEllipse(map(pt), pts.radius_px, pts.radius_px);
  }
  if (!caption_.isEmpty()) {
    p.setPen(Qt::white);
    p.drawText(QRectF(4, height() - 18, width() - 8, 16), Qt::AlignLeft | Qt::AlignVCenter, caption_);
  }
}

HeatMapWidget::HeatMapWidget(QWidget* parent) : QWidget(parent) { setMinimumSize(160, 120); }

void HeatMapWidget::setGrid(const CoverageGrid& g) {
  grid_ = g;
  update();
}

QImage HeatMapWidget::render(const CoverageGrid& g, QSize size) {
  QImage img(size, QImage::Format_RGB32);
  img.fill(QColor(20, 20, 28));
  QPainter p(&img);
  if (g.cols <= 0) return img;
  const QRectF r = fitRect(QSizeF(g.width, g.height), QRectF(0, 0, size.width(), size.height()));
  p.fillRect(r, QColor(10, 10, 60));
  const int mx = std::max(1, g.maxCount());
  const double cw = r.width() / g.cols, ch = r.height() / g.rows;
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.cols; ++x) {
      const int c = g.at(x, y);
      if (c) p.fillRect(QRectF(r.left() + x * cw, r.top() + y * ch, cw - 0.5, ch - 0.5), heatColour(double(c) / mx));
    }
  p.setPen(QColor(200, 200, 200));
  p.drawRect(r.adjusted(0, 0, -1, -1));
  return img;
}

void HeatMapWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.drawImage(0, 0, render(grid_, size()));
}

RmsBarChart::RmsBarChart(QWidget* parent) : QWidget(parent) {
  setMinimumHeight(120);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
  setCursor(Qt::PointingHandCursor);
}

void RmsBarChart::setBars(std::vector<double> rms, std::vector<State> states, double overall) {
  rms_ = std::move(rms);
  states_ = std::move(states);
  overall_ = overall;
  if (selected_ >= int(rms_.size())) selected_ = -1;
  update();
}

void RmsBarChart::setSelected(int i) {
  selected_ = i;
  update();
}

namespace {
struct ChartGeom {
  QRectF plot;
  double vmax;
  double bw;
};
ChartGeom chartGeom(const std::vector<double>& rms, double overall, QSizeF size) {
  ChartGeom g;
  g.plot = QRectF(44, 8, std::max(10.0, size.width() - 52), std::max(10.0, size.height() - 30));
  g.vmax = std::max(overall * 1.5, 1e-3);
  for (double v : rms) g.vmax = std::max(g.vmax, v * 1.1);
  g.bw = rms.empty() ? 1 : g.plot.width() / rms.size();
  return g;
}
void drawChart(QPainter& p, const std::vector<double>& rms, const std::vector<RmsBarChart::State>& st, double overall,
               int selected, QSizeF size) {
  p.fillRect(QRectF(QPointF(0, 0), size), Qt::white);
  const ChartGeom g = chartGeom(rms, overall, size);
  p.setPen(Qt::black);
  p.drawLine(g.plot.bottomLeft(), g.plot.bottomRight());
  p.drawLine(g.plot.bottomLeft(), g.plot.topLeft());
  QFont f = p.font();
  f.setPointSizeF(7.5);
  p.setFont(f);
  for (double t : {0.0, 0.5, 1.0}) {
    const double v = g.vmax * t, y = g.plot.bottom() - g.plot.height() * t;
    p.drawText(QRectF(0, y - 7, 40, 14), Qt::AlignRight | Qt::AlignVCenter, QString::number(v, 'f', 2));
  }
  p.drawText(QRectF(0, size.height() - 16, size.width(), 16), Qt::AlignCenter, QObject::tr("view (RMS px)"));
  for (std::size_t i = 0; i < rms.size(); ++i) {
    const double h = g.plot.height() * std::min(1.0, rms[i] / g.vmax);
    const QRectF b(g.plot.left() + i * g.bw + 1, g.plot.bottom() - h, std::max(1.0, g.bw - 2), h);
    QColor c = st[i] == RmsBarChart::State::Used ? QColor(50, 110, 200)
               : st[i] == RmsBarChart::State::Outlier ? QColor(210, 50, 40) : QColor(160, 160, 160);
    p.fillRect(b, c);
    if (int(i) == selected) {
      p.setPen(QPen(Qt::black, 2));
      p.drawRect(b.adjusted(-1, -1, 1, 1));
    }
  }
  if (overall > 0) {
    const double y = g.plot.bottom() - g.plot.height() * overall / g.vmax;
    p.setPen(QPen(QColor(0, 140, 0), 1.5, Qt::DashLine));
    p.drawLine(QPointF(g.plot.left(), y), QPointF(g.plot.right(), y));
    p.drawText(QRectF(g.plot.right() - 120, y - 14, 118, 12), Qt::AlignRight,
               QObject::tr("overall %1 px").arg(overall, 0, 'f', 3));
  }
}
}  // namespace

QRectF RmsBarChart::barRect(int i) const {
  const ChartGeom g = chartGeom(rms_, overall_, size());
  return QRectF(g.plot.left() + i * g.bw, g.plot.top(), g.bw, g.plot.height());
}

QImage RmsBarChart::render(const std::vector<double>& rms, const std::vector<State>& states, double overall, QSize size) {
  QImage img(size, QImage::Format_RGB32);
  QPainter p(&img);
  drawChart(p, rms, states, overall, -1, size);
  return img;
}

void RmsBarChart::paintEvent(QPaintEvent*) {
  QPainter p(this);
  drawChart(p, rms_, states_, overall_, selected_, size());
}

void RmsBarChart::mousePressEvent(QMouseEvent* e) {
  for (int i = 0; i < count(); ++i)
    if (barRect(i).contains(e->pos())) {
      setSelected(i);
      emit clicked(i);
      return;
    }
}

ConditionGauge::ConditionGauge(QWidget* parent) : QWidget(parent) { setMinimumSize(200, 34); }

void ConditionGauge::setCondition(double c, double warn, double fail) {
  c_ = c;
  warn_ = warn;
  fail_ = fail;
  update();
}

void ConditionGauge::paintEvent(QPaintEvent*) {
  QPainter p(this);
  const QRectF r(4, 4, width() - 8, height() - 20);
  const double lmax = std::log(fail_ * 2.5);
  auto xAt = [&](double v) { return r.left() + r.width() * std::clamp(std::log(std::max(1.0, v)) / lmax, 0.0, 1.0); };
  p.fillRect(QRectF(r.left(), r.top(), xAt(warn_) - r.left(), r.height()), QColor(120, 200, 120));
  p.fillRect(QRectF(xAt(warn_), r.top(), xAt(fail_) - xAt(warn_), r.height()), QColor(240, 190, 80));
  p.fillRect(QRectF(xAt(fail_), r.top(), r.right() - xAt(fail_), r.height()), QColor(220, 90, 80));
  if (c_ > 0) {
    const double x = xAt(std::isfinite(c_) ? c_ : fail_ * 2.5);
    p.setPen(QPen(Qt::black, 3));
    p.drawLine(QPointF(x, r.top() - 2), QPointF(x, r.bottom() + 2));
  }
  QFont f = p.font();
  f.setPointSizeF(7.5);
  p.setFont(f);
  p.setPen(Qt::black);
  for (double v : {1.0, warn_, fail_})
    p.drawText(QRectF(xAt(v) - 20, r.bottom() + 1, 40, 14), Qt::AlignCenter, QString::number(v));
}

PlanePointsView::PlanePointsView(QWidget* parent) : QWidget(parent) { setMinimumSize(220, 160); }

void PlanePointsView::setPoints(std::vector<std::array<double, 4>> points, double w, double h, const QString& caption) {
  pts_ = std::move(points);
  w_ = w;
  h_ = h;
  caption_ = caption;
  update();
}

void PlanePointsView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::white);
  const QRectF area = QRectF(rect()).adjusted(10, 10, -10, -26);
  // Points in the plate frame (origin at the plate centre, metres); the plate drawn dashed around it.
  double ext = std::max(w_, h_) / 2;
  for (const auto& q : pts_) ext = std::max({ext, std::abs(q[0]), std::abs(q[1])});
  const double cu = 0, cv = 0;
  const double s = std::min(area.width(), area.height()) / (2.3 * ext);
  auto map = [&](double u, double v) { return QPointF(area.center().x() + (u - cu) * s, area.center().y() + (v - cv) * s); };
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(QPen(QColor(60, 60, 60), 1.5, Qt::DashLine));
  p.drawRect(QRectF(map(cu - w_ / 2, cv - h_ / 2), map(cu + w_ / 2, cv + h_ / 2)));
  for (const auto& q : pts_) {
    const QColor c = QColor::fromHsvF(std::fmod(std::abs(q[2]) * 0.13, 1.0), 0.85, 0.85);
    p.setPen(Qt::NoPen);
    p.setBrush(c);
    p.drawEllipse(map(q[0], q[1]), 2.2, 2.2);
  }
  p.setPen(Qt::black);
  p.drawText(QRectF(4, height() - 20, width() - 8, 18), Qt::AlignLeft | Qt::AlignVCenter, caption_);
}

}  // namespace thermomap::gui
