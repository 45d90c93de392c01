#pragma once
// Axes, ticks and the simple charts drawn with them (QPainter, Qt GUI only): the one place where ThermoMap's
// figures get their tick values, labels, grids and frames. Used by the trajectory figure (`eval --plot`, the
// survey report, the GUI's export), the report's temperature histogram and the GUI's line profile.
#include <QColor>
#include <QPen>
#include <QPointF>
#include <QRectF>
#include <QString>
#include <functional>
#include <vector>

class QPainter;

namespace thermomap::plot {

// "Nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi] with about `target` ticks.
std::vector<double> niceTicks(double lo, double hi, int target);
// A tick value with as many decimals as its step needs, never "-0".
QString tickLabel(double v, double step);

struct AxesStyle {
  QColor ink{30, 30, 30};      // frame, ticks, labels
  QColor grid{225, 225, 225};  // grid lines (Qt::NoPen style: none)
  Qt::PenStyle grid_style = Qt::SolidLine;
};

// A linear data-to-pixel panel.
struct Panel {
  QRectF rect;
  double xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  QPointF at(double x, double y) const {
    return {rect.left() + (x - xlo) / (xhi - xlo) * rect.width(), rect.bottom() - (y - ylo) / (yhi - ylo) * rect.height()};
  }
};

// Where the tick labels went (tests read them back).
struct TickLabels {
  std::vector<QString> labels;
  std::vector<QRectF> boxes;
};

// Grid lines, ticks and their labels ("10 m") below and left of the panel; the frame with paintFrame.
void paintTicks(QPainter& p, const Panel& panel, const std::vector<double>& xticks, const std::vector<double>& yticks,
                const QString& xunit, const QString& yunit, const AxesStyle& style = {}, TickLabels* out = nullptr);
void paintFrame(QPainter& p, const QRectF& rect, const AxesStyle& style = {});
// A title above the panel (left) and axis names centred below it and rotated left of it (empty: none).
void paintAxisNames(QPainter& p, const QRectF& rect, const QString& title, const QString& xname, const QString& yname,
                    double yname_x, const AxesStyle& style = {});

// A polyline through (x, y), broken at non-finite y.
void paintLine(QPainter& p, const Panel& panel, const std::vector<double>& x, const std::vector<double>& y, const QPen& pen);

// A histogram of `counts` over [lo, hi] in equal bins, each bar coloured by colour(bin centre), with nice ticks on
// both axes (x labelled through x_value, e.g. kelvin to degrees C), the frame and the axis names.
void paintHistogram(QPainter& p, const QRectF& rect, const std::vector<std::size_t>& counts, double lo, double hi,
                    const std::function<QColor(double)>& colour, const std::function<double(double)>& x_value,
                    const QString& xname, const QString& yname, const AxesStyle& style = {});

}  // namespace thermomap::plot
