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
#include <fstream>
#include <sstream>

#include "thermomap/io/types.h"
#include "thermomap/plot/axes.h"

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

const char* axisName(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

void paintSeries(QPainter& p, const QRectF& rect, const std::vector<double>& t, const std::vector<double>& v,
                 const QColor& colour, const QString& title, double t_lo, double t_hi) {
  p.fillRect(rect, Qt::white);
  if (v.empty()) {  // no reference: nothing to compare with
    paintFrame(p, rect);
    p.setPen(kInk);
    p.drawText(rect, Qt::AlignCenter, "no ground truth: the errors need a reference trajectory");
    p.drawText(QRectF(rect.left(), rect.top() - 22, rect.width(), 20), Qt::AlignLeft | Qt::AlignBottom, title);
    return;
  }
  double vmax = 0;
  for (double e : v) vmax = std::max(vmax, e);
  if (!(vmax > 0)) vmax = 1e-3;
  const auto yt = niceTicks(0, vmax * 1.05, 4);
  const auto xt = niceTicks(t_lo, t_hi, 6);
  const Panel pn{rect, t_lo, t_hi > t_lo ? t_hi : t_lo + 1, 0, std::max(vmax * 1.05, yt.back())};
  paintTicks(p, pn, xt, yt, "s", "m");
  paintFrame(p, rect);
  paintLine(p, pn, t, v, QPen(colour, 1.6));
  if (v.size() < 60) {  // few samples (RPE pairs): mark each
    p.save();
    p.setClipRect(rect);
    p.setPen(QPen(colour, 1.6));
    p.setBrush(colour);
    for (std::size_t k = 0; k < std::min(t.size(), v.size()); ++k) p.drawEllipse(pn.at(t[k], v[k]), 3, 3);
    p.restore();
  }
  paintAxisNames(p, rect, title, QString(), QString(), 0);
}

}  // namespace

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
  if (r.ref_positions.empty() && r.est_positions_aligned.empty()) lo = hi = Vec3::Zero();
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
  const Panel pn{area, cx - half_w, cx + half_w, cy - half_h, cy + half_h};
  const int target_x = std::max(3, int(area.width() / (fm.horizontalAdvance("-000 m") * 2.2)));
  TickLabels ticks;
  paintTicks(p, pn, niceTicks(pn.xlo, pn.xhi, target_x), niceTicks(pn.ylo, pn.yhi, std::max(3, int(area.height() / 60))),
             "m", "m", AxesStyle{}, &ticks);
  lay.tick_labels = ticks.labels;
  lay.tick_label_boxes = ticks.boxes;
  paintFrame(p, area);
  p.setPen(kInk);
  p.drawText(QRectF(area.left(), area.bottom() + 1.3 * fm.height() + 6, area.width(), fm.height()), Qt::AlignCenter,
             QString("%1 [m]").arg(axisName(lay.axis0)));
  p.save();
  p.translate(12, area.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-area.height() / 2, -fm.height() / 2, area.height(), fm.height()), Qt::AlignCenter,
             QString("%1 [m]").arg(axisName(lay.axis1)));
  p.restore();

  const bool has_ref = !r.ref_positions.empty() && r.ape_errors.size() == r.est_positions_aligned.size();
  p.save();
  p.setClipRect(area);
  auto px = [&](const Vec3& q) { return lay.toPixel(q[lay.axis0], q[lay.axis1]); };
  // Reference: dashed grey.
  QPainterPath ref;
  for (std::size_t k = 0; k < r.ref_positions.size(); ++k) k ? ref.lineTo(px(r.ref_positions[k])) : ref.moveTo(px(r.ref_positions[k]));
  QPen dash(kRef, 1.4, Qt::DashLine);
  p.setPen(dash);
  p.drawPath(ref);
  // Estimate: segments coloured by APE (one colour without a reference).
  const double emax = has_ref ? std::max(r.ape.max, 1e-9) : 1, emin = has_ref ? r.ape.min : 0;
  for (std::size_t k = 1; k < r.est_positions_aligned.size(); ++k) {
    const double e = has_ref ? 0.5 * (r.ape_errors[k - 1] + r.ape_errors[k]) : 0.3;
    p.setPen(QPen(ramp((e - emin) / std::max(emax - emin, 1e-12)), 2.4, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(px(r.est_positions_aligned[k - 1]), px(r.est_positions_aligned[k]));
  }
  // Loop closures over the trajectories (a revisit's two keyframes are close, so the ends are marked too): the
  // estimate's own positions, through the alignment.
  p.setPen(QPen(kLoop, 2.0));
  p.setBrush(kLoop);
  for (const auto& [a, b] : o.loop_edges) {
    const QPointF pa = px(r.alignment.apply(a)), pb = px(r.alignment.apply(b));
    p.drawLine(pa, pb);
    p.drawEllipse(pa, 3, 3);
    p.drawEllipse(pb, 3, 3);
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
  // Legend in the top view's corner: only what is drawn.
  {
    struct Entry {
      QString name;
      int kind;  // 0 dashed reference, 1 estimate, 2 start, 3 end, 4 loop edge
    };
    std::vector<Entry> entries;
    if (has_ref) entries.push_back({"reference", 0});
    entries.push_back({has_ref ? "estimate (APE)" : "estimate", 1});
    entries.push_back({"start", 2});
    entries.push_back({"end", 3});
    if (!o.loop_edges.empty()) entries.push_back({QString("loop closures (%1)").arg(o.loop_edges.size()), 4});
    const QRectF lg(area.left() + 8, area.top() + 8, fm.horizontalAdvance("loop closures (0000)") + 40,
                    (double(entries.size()) + 0.6) * fm.height());
    p.setPen(QPen(kGrid, 1));
    p.setBrush(QColor(255, 255, 255, 230));
    p.drawRect(lg);
    const double y1 = lg.top() + 0.8 * fm.height(), x = lg.left() + 6;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const double y = y1 + double(i) * fm.height();
      switch (entries[i].kind) {
        case 0: p.setPen(QPen(kRef, 1.4, Qt::DashLine)), p.drawLine(QPointF(x, y), QPointF(x + 22, y)); break;
        case 1: p.setPen(QPen(ramp(has_ref ? 0.6 : 0.3), 2.4)), p.drawLine(QPointF(x, y), QPointF(x + 22, y)); break;
        case 2: p.setPen(QPen(kInk, 1.5)), p.setBrush(Qt::white), p.drawEllipse(QPointF(x + 11, y), 5, 5); break;
        case 3: p.setPen(QPen(kInk, 1.5)), p.setBrush(Qt::white), p.drawRect(QRectF(x + 6, y - 5, 10, 10)); break;
        default:
          p.setPen(QPen(kLoop, 2.0)), p.setBrush(kLoop), p.drawLine(QPointF(x + 3, y), QPointF(x + 19, y));
          p.drawEllipse(QPointF(x + 3, y), 3, 3), p.drawEllipse(QPointF(x + 19, y), 3, 3);
          break;
      }
      p.setPen(kInk);
      p.drawText(QRectF(x + 30, y - fm.height() / 2, lg.width() - 36, fm.height()), Qt::AlignLeft | Qt::AlignVCenter,
                 entries[i].name);
    }
  }
  // Colour bar with values.
  lay.colour_bar = QRectF(area.right() + 16, area.top() + 10, 16, area.height() - 20);
  if (has_ref) {
    for (int i = 0; i < int(lay.colour_bar.height()); ++i)
      p.fillRect(QRectF(lay.colour_bar.left(), lay.colour_bar.bottom() - i - 1, lay.colour_bar.width(), 1.5),
                 ramp(double(i) / std::max(1.0, lay.colour_bar.height() - 1)));
    paintFrame(p, lay.colour_bar);
    p.setPen(kInk);
    const auto bt = niceTicks(emin, emax, 5);
    const double bstep = bt.size() > 1 ? bt[1] - bt[0] : 1;
    for (double v : bt) {
      if (v < emin - 1e-12 || v > emax + 1e-12) continue;
      const double y = lay.colour_bar.bottom() - (v - emin) / std::max(emax - emin, 1e-12) * lay.colour_bar.height();
      p.drawLine(QPointF(lay.colour_bar.right(), y), QPointF(lay.colour_bar.right() + 4, y));
      p.drawText(QRectF(lay.colour_bar.right() + 6, y - fm.height() / 2, 70, fm.height()),
                 Qt::AlignLeft | Qt::AlignVCenter, tickLabel(v, bstep / 10));
    }
    p.drawText(QRectF(lay.colour_bar.left() - 10, area.top() - fm.height() - 4, 80, fm.height()), Qt::AlignLeft, "APE [m]");
  }

  // Title and figures.
  p.setPen(kInk);
  const QString figures =
      has_ref ? QString("APE RMSE %1 m (%2 % of %3 m), RPE %4 % over %5 m")
                    .arg(r.ape.rmse, 0, 'f', 3)
                    .arg(r.ape_percent(), 0, 'f', 3)
                    .arg(r.path_length_m, 0, 'f', 1)
                    .arg(r.rpe_trans_percent(), 0, 'f', 3)
                    .arg(r.rpe_delta_m, 0, 'f', 1)
              : QString("path %1 m; no ground truth").arg(r.path_length_m, 0, 'f', 1);
  const QString head = (o.title.isEmpty() ? QString() : o.title + ":  ") + figures;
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

std::vector<std::pair<Vec3, Vec3>> loopEdgesFromCsv(const std::string& path, const PoseTrajectory& est, double max_dt_s) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line) || line.rfind("current_kf,candidate_kf,current_stamp_s,candidate_stamp_s", 0) != 0)
    throw InputError(path + ": line 1: expected the loops.csv header 'current_kf,candidate_kf,current_stamp_s,"
                            "candidate_stamp_s,...' of thermomap-cli run");
  // The estimate's pose nearest in time to t (est is in time order), or null beyond max_dt_s.
  auto at = [&](double t) -> const StampedPose* {
    auto it = std::lower_bound(est.begin(), est.end(), t, [](const StampedPose& p, double v) { return p.stamp_s < v; });
    const StampedPose* best = nullptr;
    if (it != est.end()) best = &*it;
    if (it != est.begin() && (!best || t - std::prev(it)->stamp_s < best->stamp_s - t)) best = &*std::prev(it);
    return best && std::abs(best->stamp_s - t) <= max_dt_s ? best : nullptr;
  };
  std::vector<std::pair<Vec3, Vec3>> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string f[4];
    for (auto& x : f) std::getline(fields, x, ',');
    double t_cur = 0, t_cand = 0;
    try {
      std::size_t u = 0, v = 0;
      t_cur = std::stod(f[2], &u);
      t_cand = std::stod(f[3], &v);
      if (u != f[2].size() || v != f[3].size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(path + ": line " + std::to_string(n) + ": expected the two keyframe stamps (s) in columns 3 and 4");
    }
    const StampedPose *a = at(t_cur), *b = at(t_cand);
    if (a && b) out.emplace_back(a->pose.translation(), b->pose.translation());
  }
  return out;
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
