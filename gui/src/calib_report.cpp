#include "calib_report.h"

#include <QBuffer>
#include <QDateTime>
#include <QFile>
#include <QPdfWriter>
#include <QTextDocument>
#include <QUrl>
#include <cmath>
#include <stdexcept>

#include "calib_widgets.h"
#include "thermomap/buildinfo/build_info.h"

namespace thermomap::gui {

namespace {
constexpr double kDeg = M_PI / 180.0;

QString esc(const QString& s) { return s.toHtmlEscaped(); }
QString num(double v, int prec) { return QString::number(v, 'f', prec); }

struct ImageSink {
  bool embed;
  QTextDocument* doc;
  int n = 0;
  QString operator()(const QImage& img, int width_px) {
    if (img.isNull()) return {};
    QString src;
    if (embed) {
      QByteArray bytes;
      QBuffer buf(&bytes);
      buf.open(QIODevice::WriteOnly);
      img.save(&buf, "PNG");
      src = "data:image/png;base64," + QString::fromLatin1(bytes.toBase64());
    } else {
      src = QStringLiteral("img%1.png").arg(n++);
      if (doc) doc->addResource(QTextDocument::ImageResource, QUrl(src), img);
    }
    return QStringLiteral("<img src=\"%1\" width=\"%2\">").arg(src).arg(width_px);
  }
};

QString row(const QStringList& cells, bool head = false) {
  QString r = "<tr>";
  for (const auto& c : cells) r += (head ? "<th>" : "<td>") + c + (head ? "</th>" : "</td>");
  return r + "</tr>";
}
}  // namespace

QString calibReportHtml(const CalibState& st, bool embed, QTextDocument* doc) {
  ImageSink img{embed, doc};
  QString h;
  h += "<html><head><meta charset=\"utf-8\"><title>ThermoMap calibration report</title>"
       "<style>body{font-family:sans-serif} table{border-collapse:collapse} td,th{border:1px solid #999;"
       "padding:2px 6px} th{background:#eee}</style></head><body>";
  h += "<h1>ThermoMap calibration report</h1>";
  h += "<p>" + esc(QDateTime::currentDateTime().toString(Qt::ISODate)) + " &mdash; ThermoMap " +
       esc(QString::fromLatin1(thermomap::versionString())) + "</p>";
  const char* kinds[] = {"image folder", "recorded session", "ROS bag", "live camera"};
  h += "<h2>Source and board</h2><table>";
  h += row({"source", esc(QString::fromLatin1(kinds[int(st.kind)])) + ": " + esc(st.path)});
  h += row({"board", QStringLiteral("%1 x %2 inner corners, %3 mm squares, plate %4 x %5 m")
                         .arg(st.board.cols).arg(st.board.rows).arg(st.board.square_m * 1000)
                         .arg(st.board.plateWidth()).arg(st.board.plateHeight())});
  h += row({"images / frames examined", QString::number(st.examined)});
  h += row({"board detected in", QString::number(st.detected)});
  h += row({"views kept", QString::number(st.views.size())});
  h += "</table>";
  if (!st.missed.empty()) {
    QStringList m;
    for (const auto& f : st.missed) m << esc(QString::fromStdString(f));
    h += "<p>No board found in: " + m.join(", ") + "</p>";
  }
  const CoverageAssessment a = assessCoverage(st.views, st.board, st.width, st.height);
  h += "<h2>Coverage</h2><p>X " + num(100 * a.bars.progress[0], 0) + " %, Y " + num(100 * a.bars.progress[1], 0) +
       " %, size " + num(100 * a.bars.progress[2], 0) + " %, skew " + num(100 * a.bars.progress[3], 0) +
       " %; kept corners cover " + num(100 * a.image_fill, 0) + " % of the image.</p>";
  h += img(HeatMapWidget::render(coverageGrid(st.views, st.width, st.height), QSize(480, 384)), 360);
  if (st.intrinsics) {
    const IntrinsicsResult& r = *st.intrinsics;
    const auto& c = r.camera;
    auto sd = [&](std::size_t k) { return k < r.std_dist.size() ? r.std_dist[k] : 0.0; };
    h += "<h2>Intrinsics</h2><table>";
    h += row({"parameter", "value", "1-sigma"}, true);
    h += row({"reprojection RMS (px)", num(r.rms_px, 3), ""});
    h += row({"views used", QString::number(r.used.size()) + " of " + QString::number(st.intrinsics_inputs.size()), ""});
    h += row({"fx", num(c.fx, 3), num(r.std_fx, 3)});
    h += row({"fy", num(c.fy, 3), num(r.std_fy, 3)});
    h += row({"cx", num(c.cx, 3), num(r.std_cx, 3)});
    h += row({"cy", num(c.cy, 3), num(r.std_cy, 3)});
    h += row({"k1", num(c.k1, 5), num(sd(0), 5)});
    h += row({"k2", num(c.k2, 5), num(sd(1), 5)});
    h += row({"p1", num(c.p1, 5), num(sd(2), 5)});
    h += row({"p2", num(c.p2, 5), num(sd(3), 5)});
    h += row({"k3", num(c.k3, 5), num(sd(4), 5)});
    h += "</table>";
    std::vector<double> rms;
    std::vector<RmsBarChart::State> states;
    for (std::size_t j = 0; j < st.intrinsics_inputs.size() && j < r.view_rms_px.size(); ++j) {
      rms.push_back(r.view_rms_px[j]);
      states.push_back(std::find(r.rejected.begin(), r.rejected.end(), j) != r.rejected.end()
                           ? RmsBarChart::State::Outlier : RmsBarChart::State::Used);
    }
    h += "<p>Per-view reprojection RMS (red: removed as outliers):</p>";
    h += img(RmsBarChart::render(rms, states, r.rms_px, QSize(720, 200)), 640);
  }
  if (st.extrinsics && !st.skip_extrinsics) {
    const SessionExtrinsicsResult& e = *st.extrinsics;
    const ExtrinsicsReport& rep = e.report;
    const Vec3 t = rep.T_cam_lidar.translation(), rpy = rep.T_cam_lidar.so3().toRPY() / kDeg;
    h += "<h2>LiDAR extrinsics (T_cam_lidar)</h2><table>";
    h += row({"", "x (m)", "y (m)", "z (m)", "roll (deg)", "pitch (deg)", "yaw (deg)"}, true);
    h += row({"value", num(t.x(), 4), num(t.y(), 4), num(t.z(), 4), num(rpy.x(), 3), num(rpy.y(), 3), num(rpy.z(), 3)});
    h += row({"1-sigma", num(rep.std_trans_m.x(), 4), num(rep.std_trans_m.y(), 4), num(rep.std_trans_m.z(), 4),
              num(rep.std_rot_deg.x(), 3), num(rep.std_rot_deg.y(), 3), num(rep.std_rot_deg.z(), 3)});
    const Vec3 t0 = e.initial.translation(), r0 = e.initial.so3().toRPY() / kDeg;
    h += row({"nominal (kept)", num(t0.x(), 4), num(t0.y(), 4), num(t0.z(), 4), num(r0.x(), 3), num(r0.y(), 3), num(r0.z(), 3)});
    h += "</table><p>point-to-plane RMS " + num(1000 * rep.point_to_plane_rms_m, 1) + " mm, held-out views " +
         num(1000 * rep.holdout_rms_m, 1) + " mm; normal condition " + num(rep.condition, 2) + "; " +
         QString::number(rep.views_used) + " poses used; " + (rep.converged ? "converged" : "NOT converged") + ".</p>";
    if (e.has_truth)
      h += "<p>Simulated session, against the truth: rotation " + num(rotationErrorDeg(rep.T_cam_lidar, e.truth), 3) +
           " deg, translation " + num(1000 * translationError(rep.T_cam_lidar, e.truth), 1) + " mm.</p>";
    for (const auto& w : rep.warnings) h += "<p>warning: " + esc(QString::fromStdString(w)) + "</p>";
    h += "<table>" + row({"pose", "LiDAR points", "rings", "plane-fit RMS (mm)"}, true);
    for (const auto& o : e.observations)
      h += row({esc(QString::fromStdString(o.source)), QString::number(o.lidar_points.size()), QString::number(o.rings),
                num(1000 * o.plane_fit_rms_m, 1)});
    h += "</table>";
    if (!e.rejected.empty()) {
      h += "<p>Views not used:</p><ul>";
      for (const auto& x : e.rejected) h += "<li>" + esc(QString::fromStdString(x.source + ": " + x.reason)) + "</li>";
      h += "</ul>";
    }
  }
  if (!st.verify_new.isNull()) {
    h += "<h2>Verification</h2><p>Edge alignment (1 = chance, higher is better): new " + num(st.edge_new, 2) +
         ", before " + num(st.edge_old, 2) + ".</p>";
    h += "<p>new:<br>" + img(st.verify_new, 420) + "</p><p>before:<br>" + img(st.verify_old, 420) + "</p>";
  }
  if (!st.saved_yaml.isEmpty()) h += "<p>Written to " + esc(st.saved_yaml) + "</p>";
  h += "</body></html>";
  return h;
}

void writeCalibReport(const CalibState& st, const QString& html_path, const QString& pdf_path) {
  if (!html_path.isEmpty()) {
    QFile f(html_path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate))
      throw std::runtime_error(html_path.toStdString() + ": cannot write the report: " + f.errorString().toStdString());
    const QByteArray bytes = calibReportHtml(st, true).toUtf8();
    if (f.write(bytes) != bytes.size() || !f.flush())
      throw std::runtime_error(html_path.toStdString() + ": cannot write the report: " + f.errorString().toStdString());
  }
  if (!pdf_path.isEmpty()) {
    QTextDocument doc;
    doc.setHtml(calibReportHtml(st, false, &doc));
    QPdfWriter pdf(pdf_path);
    pdf.setPageSize(QPageSize(QPageSize::A4));
    pdf.setResolution(150);
    pdf.setTitle(QStringLiteral("ThermoMap calibration report"));
    pdf.setCreator(QStringLiteral("ThermoMap"));
    doc.print(&pdf);
    if (!QFile::exists(pdf_path)) throw std::runtime_error(pdf_path.toStdString() + ": the PDF was not written");
  }
}

}  // namespace thermomap::gui
