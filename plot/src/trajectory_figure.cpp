// The trajectory figure (see trajectory_figure.h): top view with metric axes at equal scale, APE colours and
// bar, and APE / RPE against time.
#include "thermomap/plot/trajectory_figure.h"

#include <QFileInfo>
#include <QFontMetricsF>
#include <QGuiApplication>
#include <QPainter>
#include <QPainterPath>
#include <QPdfWriter>
#include <QSvgGenerator>
#include <algorithm>
#include <cmath>

#include "thermomap/io/types.h"

namespace thermomap::plot {
namespace {

const QColor kInk(30, 30, 30), kGrid(225, 225, 225), kRef(110, 110, 110), kLoop(200, 0, 200);

// APE colour ramp (viridis-like: dark blue -> green -> yellow), readable on white and in grey print.
QColor ramp(double t) {
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, int(t));
  const double f = t - i;
  return QColor(int(stops[i][0] + f * (stops[i + 1][0] - stops[i][0])),
                int(stops[i][1] + f * (stops[i + 1][1] - stops[i][1])),
                int(stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
}

QString number(double v, double step) {
  const int digits = step >= 1 ? 0 : std::min(6, int(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0;  // no "-0"
  return QString::number(v, 'f', digits);
}

void drawFrame(QPainter& p, const QRectF& r) {
  p.setPen(QPen(kInk, 1.2));
  p.setBrush(Qt::NoBrush);
  p.drawRect(r);
}

// Generic x/y panel: data -> pixel by linear maps.
struct Panel {
  QRectF rect;
  double xlo, xhi, ylo, yhi;
  QPointF at(double x, double y) const {
    return {rect.left() + (x - xlo) / (xhi - xlo) * rect.width(), rect.bottom() - (y - ylo) / (yhi - ylo) * rect.height()};
  }
};

void drawTicks(QPainter& p, const Panel& pn, const std::vector<double>& xt, const std::vector<double>& yt,
               const QString& xunit, const QString& yunit, FigureLayout* lay) {
  const QFontMetricsF fm(p.font());
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double x : xt) {
    const QPointF a = pn.at(x, pn.ylo);
    p.setPen(QPen(kGrid, 1));
    p.drawLine(QPointF(a.x(), pn.rect.top()), QPointF(a.x(), pn.rect.bottom()));
    p.setPen(QPen(kInk, 1));
    p.drawLine(a, a + QPointF(0, 5));
    const QString s = number(x, xstep) + (xunit.isEmpty() ? "" : " " + xunit);
    const QRectF box(a.x() - fm.horizontalAdvance(s) / 2 - 1, a.y() + 7, fm.horizontalAdvance(s) + 2, fm.height());
    p.drawText(box, Qt::AlignCenter, s);
    if (lay) lay->tick_labels.push_back(s), lay->tick_label_boxes.push_back(box);
  }
  for (double y : yt) {
    const QPointF a = pn.at(pn.xlo, y);
    p.setPen(QPen(kGrid, 1));
    p.drawLine(QPointF(pn.rect.left(), a.y()), QPointF(pn.rect.right(), a.y()));
    p.setPen(QPen(kInk, 1));
    p.drawLine(a, a - QPointF(5, 0));
    const QString s = number(y, ystep) + (yunit.isEmpty() ? "" : " " + yunit);
    const double w = fm.horizontalAdvance(s) + 2;
    const QRectF box(a.x() - 8 - w, a.y() - fm.height() / 2, w, fm.height());
    p.drawText(box, Qt::AlignRight | Qt::AlignVCenter, s);
    if (lay) lay->tick_labels.push_back(s), lay->tick_label_boxes.push_back(box);
  }
}

const char* axisName(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

void paintSeries(QPainter& p, const QRectF& rect, const std::vector<double>& t, const std::vector<double>& v,
                 const QColor& colour, const QString& title, double t_lo, double t_hi) {
  double vmax = 0;
  for (double e : v) vmax = std::max(vmax, e);
  if (!(vmax > 0)) vmax = 1e-3;
  const auto yt = niceTicks(0, vmax * 1.05, 4);
  const auto xt = niceTicks(t_lo, t_hi, 6);
  Panel pn{rect, t_lo, t_hi > t_lo ? t_hi : t_lo + 1, 0, std::max(vmax * 1.05, yt.back())};
  p.fillRect(rect, Qt::white);
  drawTicks(p, pn, xt, yt, "s", "m", nullptr);
  drawFrame(p, rect);
  p.save();
  p.setClipRect(rect);
  QPainterPath path;
  for (std::size_t k = 0; k < std::min(t.size(), v.size()); ++k) {
    const QPointF q = pn.at(t[k], v[k]);
    if (k == 0) path.moveTo(q);
    else path.lineTo(q);
  }
  p.setPen(QPen(colour, 1.6));
  p.drawPath(path);
  if (v.size() < 60) {  // few samples (RPE pairs): mark each
    p.setBrush(colour);
    for (std::size_t k = 0; k < std::min(t.size(), v.size()); ++k) p.drawEllipse(pn.at(t[k], v[k]), 3, 3);
  }
  p.restore();
  p.setPen(kInk);
  p.drawText(QRectF(rect.left(), rect.top() - 22, rect.width(), 20), Qt::AlignLeft | Qt::AlignBottom, title);
}

}  // namespace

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

FigureLayout paintTrajectoryFigure(QPainter& p, const EvalResult& r, const FigureOptions& o) {
  FigureLayout lay;
  const double W = o.width, H = o.height;
  p.setRenderHint(QPainter::Antialiasing, true);
  p.fillRect(QRectF(0, 0, W, H), Qt::white);
  QFont font = p.font();
  font.setPixelSize(std::max(10, int(std::lround(H / 55))));
  p.setFont(font);
  const QFontMetricsF fm(font);

  // The top view on the left (a square-ish area), the two time panels on the right.
  const double margin_l = fm.horizontalAdvance("-0000.0 m") + 16, margin_b = 2.6 * fm.height() + 8, top = 2.2 * fm.height();
  const double left_w = std::min(W * 0.58, H + margin_l);
  QRectF area(margin_l, top, left_w - margin_l - 90, H - top - margin_b);

  // The two axes of largest extent (a camera frame's x-z, a world frame's x-y).
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto* v : {&r.ref_positions, &r.est_positions_aligned})
    for (const auto& q : *v) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  if (r.ref_positions.empty()) lo = hi = Vec3::Zero();
  const Vec3 ext = hi - lo;
  int small = 0;
  for (int k = 1; k < 3; ++k)
    if (ext[k] < ext[small]) small = k;
  lay.axis0 = small == 0 ? 1 : 0;
  lay.axis1 = small == 2 ? 1 : 2;
  // Equal scale, framed to the data: the larger extent fills its side, the other is centred.
  const double ex = std::max(ext[lay.axis0], 1e-3), ey = std::max(ext[lay.axis1], 1e-3);
  const double pad = 0.06;
  lay.scale = std::min(area.width() / (ex * (1 + 2 * pad)), area.height() / (ey * (1 + 2 * pad)));
  const double cx = 0.5 * (lo[lay.axis0] + hi[lay.axis0]), cy = 0.5 * (lo[lay.axis1] + hi[lay.axis1]);
  const double half_w = area.width() / (2 * lay.scale), half_h = area.height() / (2 * lay.scale);
  lay.x0 = area.center().x() - lay.scale * cx;
  lay.y0 = area.center().y() + lay.scale * cy;
  lay.top_view = area;
  Panel pn{area, cx - half_w, cx + half_w, cy - half_h, cy + half_h};
  const int target_x = std::max(3, int(area.width() / (fm.horizontalAdvance("-000 m") * 2.2)));
  drawTicks(p, pn, niceTicks(pn.xlo, pn.xhi, target_x), niceTicks(pn.ylo, pn.yhi, std::max(3, int(area.height() / 60))),
            "m", "m", &lay);
  drawFrame(p, area);
  p.setPen(kInk);
  p.drawText(QRectF(area.left(), area.bottom() + 1.3 * fm.height() + 6, area.width(), fm.height()), Qt::AlignCenter,
             QString("%1 [m]").arg(axisName(lay.axis0)));
  p.save();
  p.translate(12, area.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-area.height() / 2, -fm.height() / 2, area.height(), fm.height()), Qt::AlignCenter,
             QString("%1 [m]").arg(axisName(lay.axis1)));
  p.restore();

  p.save();
  p.setClipRect(area);
  auto px = [&](const Vec3& q) { return lay.toPixel(q[lay.axis0], q[lay.axis1]); };
  // Loop edges under the trajectories.
  p.setPen(QPen(kLoop, 1.2));
  for (auto [a, b] : o.loop_edges)
    if (a < r.est_positions_aligned.size() && b < r.est_positions_aligned.size())
      p.drawLine(px(r.est_positions_aligned[a]), px(r.est_positions_aligned[b]));
  // Reference: dashed grey.
  QPainterPath ref;
  for (std::size_t k = 0; k < r.ref_positions.size(); ++k) k ? ref.lineTo(px(r.ref_positions[k])) : ref.moveTo(px(r.ref_positions[k]));
  QPen dash(kRef, 1.4, Qt::DashLine);
  p.setPen(dash);
  p.drawPath(ref);
  // Estimate: segments coloured by APE.
  const double emax = std::max(r.ape.max, 1e-9), emin = r.ape.min;
  for (std::size_t k = 1; k < r.est_positions_aligned.size(); ++k) {
    const double e = 0.5 * (r.ape_errors[k - 1] + r.ape_errors[k]);
    p.setPen(QPen(ramp((e - emin) / std::max(emax - emin, 1e-12)), 2.4, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(px(r.est_positions_aligned[k - 1]), px(r.est_positions_aligned[k]));
  }
  // Start (circle) and end (square).
  if (!r.est_positions_aligned.empty()) {
    p.setPen(QPen(kInk, 1.5));
    p.setBrush(Qt::white);
    p.drawEllipse(px(r.est_positions_aligned.front()), 6, 6);
    const QPointF e = px(r.est_positions_aligned.back());
    p.drawRect(QRectF(e.x() - 5, e.y() - 5, 10, 10));
  }
  p.restore();
  // Legend in the top view's corner.
  {
    const QRectF lg(area.left() + 8, area.top() + 8, fm.horizontalAdvance("reference (dashed)") + 40, 4.6 * fm.height());
    p.setPen(QPen(kGrid, 1));
    p.setBrush(QColor(255, 255, 255, 230));
    p.drawRect(lg);
    const double y1 = lg.top() + 0.8 * fm.height(), x = lg.left() + 6;
    p.setPen(QPen(kRef, 1.4, Qt::DashLine));
    p.drawLine(QPointF(x, y1), QPointF(x + 22, y1));
    p.setPen(QPen(ramp(0.6), 2.4));
    p.drawLine(QPointF(x, y1 + fm.height()), QPointF(x + 22, y1 + fm.height()));
    p.setPen(QPen(kInk, 1.5));
    p.setBrush(Qt::white);
    p.drawEllipse(QPointF(x + 11, y1 + 2 * fm.height()), 5, 5);
    p.drawRect(QRectF(x + 6, y1 + 3 * fm.height() - 5, 10, 10));
    p.setPen(kInk);
    const QString names[4] = {"reference", "estimate (APE)", "start", "end"};
    for (int i = 0; i < 4; ++i)
      p.drawText(QRectF(x + 30, y1 + i * fm.height() - fm.height() / 2, lg.width() - 36, fm.height()),
                 Qt::AlignLeft | Qt::AlignVCenter, names[i]);
  }
  // Colour bar with values.
  lay.colour_bar = QRectF(area.right() + 16, area.top() + 10, 16, area.height() - 20);
  for (int i = 0; i < int(lay.colour_bar.height()); ++i)
    p.fillRect(QRectF(lay.colour_bar.left(), lay.colour_bar.bottom() - i - 1, lay.colour_bar.width(), 1.5),
               ramp(double(i) / std::max(1.0, lay.colour_bar.height() - 1)));
  drawFrame(p, lay.colour_bar);
  p.setPen(kInk);
  const auto bt = niceTicks(emin, emax, 5);
  const double bstep = bt.size() > 1 ? bt[1] - bt[0] : 1;
  for (double v : bt) {
    if (v < emin - 1e-12 || v > emax + 1e-12) continue;
    const double y = lay.colour_bar.bottom() - (v - emin) / std::max(emax - emin, 1e-12) * lay.colour_bar.height();
    p.drawLine(QPointF(lay.colour_bar.right(), y), QPointF(lay.colour_bar.right() + 4, y));
    p.drawText(QRectF(lay.colour_bar.right() + 6, y - fm.height() / 2, 70, fm.height()), Qt::AlignLeft | Qt::AlignVCenter,
               number(v, bstep / 10));
  }
  p.drawText(QRectF(lay.colour_bar.left() - 10, area.top() - fm.height() - 4, 80, fm.height()), Qt::AlignLeft, "APE [m]");

  // Title and figures.
  const QString head = (o.title.isEmpty() ? QString() : o.title + ":  ") +
                       QString("APE RMSE %1 m (%2 % of %3 m), RPE %4 % over %5 m")
                           .arg(r.ape.rmse, 0, 'f', 3)
                           .arg(r.ape_percent(), 0, 'f', 3)
                           .arg(r.path_length_m, 0, 'f', 1)
                           .arg(r.rpe_trans_percent(), 0, 'f', 3)
                           .arg(r.rpe_delta_m, 0, 'f', 1);
  p.drawText(QRectF(margin_l, 4, W - margin_l - 10, fm.height() * 1.4), Qt::AlignLeft | Qt::AlignVCenter, head);

  // APE and RPE against time.
  const double rx = left_w + fm.horizontalAdvance("00.000 m") + 24, rw = W - rx - 20;
  const double ph = (H - top - margin_b - 4 * fm.height()) / 2;
  lay.ape_panel = QRectF(rx, top + fm.height(), rw, ph);
  lay.rpe_panel = QRectF(rx, lay.ape_panel.bottom() + 3 * fm.height(), rw, ph);
  const double t0 = r.stamps_s.empty() ? 0 : r.stamps_s.front(), t1 = r.stamps_s.empty() ? 1 : r.stamps_s.back();
  std::vector<double> ts, rts;
  for (double t : r.stamps_s) ts.push_back(t - t0);
  for (double t : r.rpe_stamps_s) rts.push_back(t - t0);
  paintSeries(p, lay.ape_panel, ts, r.ape_errors, ramp(0.3), "APE [m] against time", 0, t1 - t0);
  paintSeries(p, lay.rpe_panel, rts, r.rpe_errors_m, QColor(200, 80, 20),
              QString("RPE [m] per %1 m against time").arg(r.rpe_delta_m, 0, 'f', 1), 0, t1 - t0);
  p.drawText(QRectF(rx, lay.rpe_panel.bottom() + 1.3 * fm.height() + 6, rw, fm.height()), Qt::AlignCenter,
             "time since the first pose [s]");
  return lay;
}

QImage renderTrajectoryFigure(const EvalResult& r, const FigureOptions& o, FigureLayout* layout) {
  QImage img(o.width, o.height, QImage::Format_RGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  const FigureLayout lay = paintTrajectoryFigure(p, r, o);
  if (layout) *layout = lay;
  return img;
}

void ensureGuiApplication() {
  static int argc = 1;
  static char name[] = "thermomap";
  static char* argv[] = {name, nullptr};
  if (!QGuiApplication::instance()) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    new QGuiApplication(argc, argv);  // lives until exit: fonts for the labels
  }
}

void writeTrajectoryFigure(const std::string& path, const EvalResult& r, const FigureOptions& o) {
  ensureGuiApplication();
  const QString file = QString::fromStdString(path);
  const QString ext = QFileInfo(file).suffix().toLower();
  bool ok = true;
  if (ext == "png") {
    ok = renderTrajectoryFigure(r, o).save(file, "PNG");
  } else if (ext == "svg") {
    QSvgGenerator svg;
    svg.setFileName(file);
    svg.setSize(QSize(o.width, o.height));
    svg.setViewBox(QRect(0, 0, o.width, o.height));
    svg.setTitle("ThermoMap trajectory");
    QPainter p;
    ok = p.begin(&svg);
    if (ok) paintTrajectoryFigure(p, r, o), ok = p.end();
  } else if (ext == "pdf") {
    QPdfWriter pdf(file);
    pdf.setPageSize(QPageSize(QSizeF(o.width, o.height), QPageSize::Point));
    pdf.setPageMargins(QMarginsF(0, 0, 0, 0));
    pdf.setResolution(72);
    pdf.setTitle("ThermoMap trajectory");
    QPainter p;
    ok = p.begin(&pdf);
    if (ok) paintTrajectoryFigure(p, r, o), ok = p.end();
  } else {
    throw InputError(path + ": plot format '" + ext.toStdString() + "' unknown (expected .png, .svg or .pdf)");
  }
  if (!ok || !QFileInfo::exists(file)) throw InputError(path + ": cannot write the plot");
}

}  // namespace thermomap::plot
