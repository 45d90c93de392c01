#include "thermomap/gui/profile_plot.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace thermomap::gui {

namespace {
// A "nice" tick step (1, 2 or 5 x 10^k) for about `n` ticks over `span`.
double niceStep(double span, int n) {
  const double raw = span / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}
}  // namespace

ProfilePlot::ProfilePlot(QWidget* parent) : QWidget(parent) {
  setObjectName("ProfilePlot");
  setToolTip(tr("Temperature along the selected line tool"));
}

void ProfilePlot::setProfile(std::vector<double> x, std::vector<double> y_c, const QString& title) {
  x_ = std::move(x);
  y_ = std::move(y_c);
  y_.resize(x_.size(), std::nan(""));
  title_ = title;
  update();
}

void ProfilePlot::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().color(QPalette::Base));
  const QColor fg = palette().color(QPalette::Text);
  p.setPen(fg);
  double lo = 1e300, hi = -1e300;
  for (double v : y_)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (x_.size() < 2 || lo > hi) {
    p.drawText(rect(), Qt::AlignCenter, tr("Draw a line tool to see its temperature profile"));
    return;
  }
  if (hi - lo < 0.2) {
    const double m = 0.5 * (hi + lo);
    lo = m - 0.1;
    hi = m + 0.1;
  }
  const double pad = 0.06 * (hi - lo);
  lo -= pad;
  hi += pad;
  const QFontMetrics fm(font());
  const QRectF plot(fm.horizontalAdvance(QStringLiteral("-000.0")) + 6, fm.height() + 6,
                    width() - fm.horizontalAdvance(QStringLiteral("-000.0")) - 16, height() - 2 * fm.height() - 12);
  if (plot.width() < 20 || plot.height() < 20) return;
  const double x0 = x_.front(), x1 = std::max(x_.back(), x0 + 1e-9);
  auto px = [&](double x, double y) {
    return QPointF(plot.left() + (x - x0) / (x1 - x0) * plot.width(), plot.bottom() - (y - lo) / (hi - lo) * plot.height());
  };
  p.drawText(QRectF(0, 2, width(), fm.height()), Qt::AlignHCenter, title_);
  // Grid and ticks.
  p.setPen(QPen(fg, 1));
  p.drawRect(plot);
  const double ys = niceStep(hi - lo, 4);
  for (double y = std::ceil(lo / ys) * ys; y <= hi; y += ys) {
    const QPointF a = px(x0, y);
    p.setPen(QPen(palette().color(QPalette::Mid), 1, Qt::DotLine));
    p.drawLine(a, QPointF(plot.right(), a.y()));
    p.setPen(fg);
    p.drawText(QRectF(0, a.y() - fm.height() / 2.0, plot.left() - 4, fm.height()), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(y, 'f', ys < 1 ? 1 : 0));
  }
  const double xs = niceStep(x1 - x0, 5);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    const QPointF a = px(x, lo);
    p.drawLine(a, a + QPointF(0, 3));
    p.drawText(QRectF(a.x() - 30, a.y() + 3, 60, fm.height()), Qt::AlignHCenter, QString::number(x, 'f', 0));
  }
  // The profile: one path, broken at NaN samples.
  QPainterPath path;
  bool pen_down = false;
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (!std::isfinite(y_[i])) {
      pen_down = false;
      continue;
    }
    const QPointF q = px(x_[i], y_[i]);
    if (pen_down) path.lineTo(q);
    else path.moveTo(q);
    pen_down = true;
  }
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(QPen(QColor(230, 90, 30), 1.8));
  p.drawPath(path);
}

}  // namespace thermomap::gui
