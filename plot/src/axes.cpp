// Axes, ticks and simple charts (see axes.h).
#include "thermomap/plot/axes.h"

#include <QFontMetricsF>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace thermomap::plot {

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) hi = lo + 1;
  target = std::max(1, target);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // The 1-2-5 step whose tick count is nearest the target.
  double step = mag, best = 1e300;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double n = (hi - lo) / (m * mag);
    if (std::abs(n - target) < best) best = std::abs(n - target), step = m * mag;
  }
  std::vector<double> t;
  const long k0 = long(std::ceil(lo / step - 1e-9)), k1 = long(std::floor(hi / step + 1e-9));
  for (long k = k0; k <= k1; ++k) t.push_back(k == 0 ? 0.0 : double(k) * step);
  return t;
}

QString tickLabel(double v, double step) {
  const int digits = step >= 1 ? 0 : std::min(6, int(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0;  // no "-0"
  return QString::number(v, 'f', digits);
}

void paintFrame(QPainter& p, const QRectF& r, const AxesStyle& style) {
  p.setPen(QPen(style.ink, 1.2));
  p.setBrush(Qt::NoBrush);
  p.drawRect(r);
}

void paintTicks(QPainter& p, const Panel& pn, const std::vector<double>& xt, const std::vector<double>& yt,
                const QString& xunit, const QString& yunit, const AxesStyle& style, TickLabels* out) {
  const QFontMetricsF fm(p.font());
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  const QPen grid(style.grid, 1, style.grid_style), ink(style.ink, 1);
  for (double x : xt) {
    const QPointF a = pn.at(x, pn.ylo);
    if (style.grid_style != Qt::NoPen) {
      p.setPen(grid);
      p.drawLine(QPointF(a.x(), pn.rect.top()), QPointF(a.x(), pn.rect.bottom()));
    }
    p.setPen(ink);
    p.drawLine(a, a + QPointF(0, 5));
    const QString s = tickLabel(x, xstep) + (xunit.isEmpty() ? "" : " " + xunit);
    const QRectF box(a.x() - fm.horizontalAdvance(s) / 2 - 1, a.y() + 7, fm.horizontalAdvance(s) + 2, fm.height());
    p.drawText(box, Qt::AlignCenter, s);
    if (out) out->labels.push_back(s), out->boxes.push_back(box);
  }
  for (double y : yt) {
    const QPointF a = pn.at(pn.xlo, y);
    if (style.grid_style != Qt::NoPen) {
      p.setPen(grid);
      p.drawLine(QPointF(pn.rect.left(), a.y()), QPointF(pn.rect.right(), a.y()));
    }
    p.setPen(ink);
    p.drawLine(a, a - QPointF(5, 0));
    const QString s = tickLabel(y, ystep) + (yunit.isEmpty() ? "" : " " + yunit);
    const double w = fm.horizontalAdvance(s) + 2;
    const QRectF box(a.x() - 8 - w, a.y() - fm.height() / 2, w, fm.height());
    p.drawText(box, Qt::AlignRight | Qt::AlignVCenter, s);
    if (out) out->labels.push_back(s), out->boxes.push_back(box);
  }
}

void paintAxisNames(QPainter& p, const QRectF& rect, const QString& title, const QString& xname, const QString& yname,
                    double yname_x, const AxesStyle& style) {
  const QFontMetricsF fm(p.font());
  p.setPen(style.ink);
  if (!title.isEmpty())
    p.drawText(QRectF(rect.left(), rect.top() - fm.height() - 4, rect.width(), fm.height() + 2),
               Qt::AlignLeft | Qt::AlignBottom, title);
  if (!xname.isEmpty())
    p.drawText(QRectF(rect.left(), rect.bottom() + 1.3 * fm.height() + 6, rect.width(), fm.height()), Qt::AlignCenter,
               xname);
  if (!yname.isEmpty()) {
    p.save();
    p.translate(yname_x, rect.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-rect.height() / 2, -fm.height() / 2, rect.height(), fm.height()), Qt::AlignCenter, yname);
    p.restore();
  }
}

void paintLine(QPainter& p, const Panel& pn, const std::vector<double>& x, const std::vector<double>& y, const QPen& pen) {
  QPainterPath path;
  bool down = false;
  for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k) {
    if (!std::isfinite(y[k]) || !std::isfinite(x[k])) {
      down = false;
      continue;
    }
    const QPointF q = pn.at(x[k], y[k]);
    if (down) path.lineTo(q);
    else path.moveTo(q);
    down = true;
  }
  p.save();
  p.setClipRect(pn.rect);
  p.setPen(pen);
  p.setBrush(Qt::NoBrush);
  p.drawPath(path);
  p.restore();
}

void paintHistogram(QPainter& p, const QRectF& rect, const std::vector<std::size_t>& counts, double lo, double hi,
                    const std::function<QColor(double)>& colour, const std::function<double(double)>& x_value,
                    const QString& xname, const QString& yname, const AxesStyle& style) {
  if (counts.empty()) return;
  const double dlo = x_value(lo), dhi = std::max(x_value(hi), dlo + 1e-9);
  const std::size_t top = std::max<std::size_t>(1, *std::max_element(counts.begin(), counts.end()));
  const auto yt = niceTicks(0, double(top), 4);
  const Panel pn{rect, dlo, dhi, 0, std::max(double(top) * 1.05, yt.back())};
  const QFontMetricsF fm(p.font());
  paintTicks(p, pn, niceTicks(dlo, dhi, std::max(3, int(rect.width() / (fm.horizontalAdvance("-00.0") * 2.5)))), yt,
             QString(), QString(), style);
  const double w = rect.width() / double(counts.size());
  for (std::size_t b = 0; b < counts.size(); ++b) {
    const double hh = rect.height() * double(counts[b]) / pn.yhi;
    p.fillRect(QRectF(rect.left() + w * double(b), rect.bottom() - hh, std::max(1.0, w - 1), hh),
               colour(lo + (double(b) + 0.5) * (hi - lo) / double(counts.size())));
  }
  paintFrame(p, rect, style);
  paintAxisNames(p, rect, QString(), xname, yname, rect.left() - fm.horizontalAdvance("000000") - 14, style);
}

}  // namespace thermomap::plot
