#include "thermomap/gui/profile_plot.h"

#include <QPainter>
#include <algorithm>
#include <cmath>

#include "thermomap/plot/axes.h"

namespace thermomap::gui {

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
  const QRectF area(fm.horizontalAdvance(QStringLiteral("-000.0")) + 14, fm.height() + 6,
                    width() - fm.horizontalAdvance(QStringLiteral("-000.0")) - 24, height() - 2 * fm.height() - 16);
  if (area.width() < 20 || area.height() < 20) return;
  const double x0 = x_.front(), x1 = std::max(x_.back(), x0 + 1e-9);
  p.drawText(QRectF(0, 2, width(), fm.height()), Qt::AlignHCenter, title_);
  // Axes from plot/ (the report's and the trajectory figure's), in the widget's palette.
  plot::AxesStyle style;
  style.ink = fg;
  style.grid = palette().color(QPalette::Mid);
  style.grid_style = Qt::DotLine;
  const plot::Panel panel{area, x0, x1, lo, hi};
  plot::paintTicks(p, panel, plot::niceTicks(x0, x1, 5), plot::niceTicks(lo, hi, 4), QString(), QString(), style);
  plot::paintFrame(p, area, style);
  p.setRenderHint(QPainter::Antialiasing);
  plot::paintLine(p, panel, x_, y_, QPen(QColor(230, 90, 30), 1.8));  // broken at NaN samples
}

}  // namespace thermomap::gui
