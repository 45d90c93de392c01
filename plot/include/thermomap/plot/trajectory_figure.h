#pragma once
// The trajectory figure, drawn as evo and the papers draw it: a top view at equal scale with axes in metres,
// framed to the data, the reference dashed and the estimate coloured by APE with a labelled colour bar,
// start and end marked, loop edges where given; and APE and RPE against time in a second panel. One module
// (QPainter, Qt GUI only) for the CLI (`eval --plot`), the GUI's export and the survey report; PNG, SVG or PDF.
// Without ground truth (engine's trajectoryWithoutReference) it draws the estimate alone and says so.
#include <QImage>
#include <QRectF>
#include <QString>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/plot/axes.h"

class QPainter;

namespace thermomap::plot {

struct FigureOptions {
  int width = 1600, height = 800;  // pixels (PNG) or points (SVG, PDF)
  QString title;                   // drawn above the top view when not empty
  // Loop closures: the two keyframe positions of each, in the estimate's own frame (drawn through the
  // evaluation's alignment).
  std::vector<std::pair<Vec3, Vec3>> loop_edges;
};

// Where things landed: the data-to-pixel mapping of the top view and the tick labels (for tests and callers
// that annotate the figure).
struct FigureLayout {
  QRectF top_view, ape_panel, rpe_panel, colour_bar;
  int axis0 = 0, axis1 = 1;              // world axes shown horizontally / vertically
  double scale = 1, x0 = 0, y0 = 0;      // pixel x = x0 + scale * p[axis0]; y = y0 - scale * p[axis1]
  std::vector<QString> tick_labels;      // of the top view's axes, e.g. "10 m"
  std::vector<QRectF> tick_label_boxes;  // where each was drawn
  QPointF toPixel(double a, double b) const { return {x0 + scale * a, y0 - scale * b}; }
};

// Paints the figure on any device (image, SVG, PDF) of options' size.
FigureLayout paintTrajectoryFigure(QPainter& p, const EvalResult& r, const FigureOptions& options);
QImage renderTrajectoryFigure(const EvalResult& r, const FigureOptions& options, FigureLayout* layout = nullptr);
// .png, .svg or .pdf by the extension; throws InputError naming the file otherwise or when it cannot be
// written. Creates a QGuiApplication (offscreen platform) when the program has none (the CLI).
void writeTrajectoryFigure(const std::string& path, const EvalResult& r, const FigureOptions& options);

// A QGuiApplication (offscreen platform unless QT_QPA_PLATFORM says otherwise) when the program has none:
// fonts for labels in the CLI. It lives until exit.
void ensureGuiApplication();

// The loop closures of a run's loops.csv (core/loop's LoopCloser::writeLoopsCsv) as estimate positions: each
// loop's two keyframe stamps looked up in `est` (nearest within max_dt_s; a loop whose stamps are not found is
// left out). InputError naming the file and line when it is not such a file.
std::vector<std::pair<Vec3, Vec3>> loopEdgesFromCsv(const std::string& path, const PoseTrajectory& est,
                                                     double max_dt_s = 0.01);

}  // namespace thermomap::plot
