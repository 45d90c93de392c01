// The survey report as HTML (images embedded) and PDF (QTextDocument printed on a QPdfWriter).
#include <QBuffer>
#include <QFile>
#include <QFileInfo>
#include <QPdfWriter>
#include <QTextDocument>
#include <QUrl>

#include <algorithm>

#include "thermomap/io/types.h"
#include "thermomap/plot/trajectory_figure.h"
#include "thermomap/report/survey_report.h"

namespace thermomap::report {

namespace {

const QSize kViewSize(1400, 900), kHistSize(1200, 420), kTrajectorySize(1500, 750);

QString dataUri(const QImage& img) {
  QByteArray bytes;
  QBuffer buf(&bytes);
  buf.open(QIODevice::WriteOnly);
  img.save(&buf, "PNG");
  return "data:image/png;base64," + QString::fromLatin1(bytes.toBase64());
}

QString esc(const QString& s) { return s.toHtmlEscaped(); }

QString c(double kelvin) { return QString::asprintf("%.1f", kelvin - kZeroCelsiusK); }

struct Figures {
  QImage plan, perspective, histogram, trajectory;
};

Figures figures(const SurveyData& d) {
  return {renderPlanView(d, kViewSize), renderPerspectiveView(d, kViewSize), renderTemperatureHistogram(d, kHistSize),
          renderTrajectory(d, kTrajectorySize)};
}

QString html(const SurveyData& d, const Figures& fig, bool embed) {
  auto src = [&](const QImage& img, const QString& name) { return embed ? dataUri(img) : name; };
  QString h;
  h += "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + esc(d.title) + "</title>";
  h += "<style>body{font-family:sans-serif;margin:24px;color:#111}table{border-collapse:collapse}"
       "td,th{border:1px solid #999;padding:3px 5px;font-size:8pt;vertical-align:middle}th{background:#e8e8e8}"
       ".hot{color:#b00000;font-weight:bold}.cold{color:#0040c0;font-weight:bold}h2{margin-top:18px}</style>";
  h += "</head><body>";
  h += "<h1>" + esc(d.title) + "</h1>";
  h += "<h2>Survey</h2><table>";
  auto row = [&](const QString& k, const QString& v) { h += "<tr><th align=\"left\">" + k + "</th><td>" + v + "</td></tr>"; };
  row("Session", esc(d.session));
  row("Result", esc(d.result_dir));
  row("Recorded", esc(d.recorded));
  row("Report generated", esc(d.generated));
  row("Thermal camera", esc(d.camera));
  row("LiDAR", esc(d.lidar));
  row("Duration", QString::asprintf("%.1f s (%d frames, %d keyframes)", d.duration_s, d.frames, d.keyframes));
  row("Path length", QString::asprintf("%.1f m", d.path_length_m));
  row("Calibration", esc(d.calibration_quality));
  row("Tracking", esc(d.tracking_quality));
  int hot = 0;
  for (const auto& a : d.anomalies) hot += a.anomaly.hot;
  row("Anomalies", QString("%1 (%2 hot, %3 cold)").arg(d.anomalies.size()).arg(hot).arg(int(d.anomalies.size()) - hot));
  h += "</table>";
  if (!fig.trajectory.isNull()) {
    h += QString("<h2>Trajectory</h2><p>Top view at equal scale%1; the error of each pose (APE) and of each %2 m "
                 "stretch (RPE) against time on the right.</p>")
             .arg(d.trajectory_eval.ref_positions.empty()
                      ? ", without ground truth"
                      : ", the reference dashed and the estimate coloured by its distance from it (APE)",
                  QString::number(d.trajectory_eval.rpe_delta_m, 'f', 1));
    h += "<p><img src=\"" + src(fig.trajectory, "trajectory.png") + "\" width=\"680\" alt=\"trajectory\"></p>";
  }
  h += "<h2>Plan view</h2><p>Map seen from above, cut 0.5 m above the path, coloured by temperature, with the path (green) and the "
       "anomalies numbered (red ring: hot, blue: cold).</p>";
  // Each figure in a paragraph of its own: QTextDocument then breaks the page before the figure, not inside
  // the caption above it.
  h += "<p><img src=\"" + src(fig.plan, "plan.png") + "\" width=\"680\" alt=\"plan view\"></p>";
  h += "<h2>Perspective view</h2><p><img src=\"" + src(fig.perspective, "perspective.png") + "\" width=\"680\" alt=\"perspective view\"></p>";
  h += "<h2>Anomalies</h2>";
  if (d.anomalies.empty()) h += "<p>No anomaly passed the threshold.</p>";
  else {
    h += "<p>Position in map coordinates (metres); dT against the background of the same surface; area on the "
         "surface; the snapshot is the most frontal, nearest keyframe with the region outlined.</p><table>";
    h += "<tr><th>No.</th><th>Class</th><th>Position (m)</th><th>Area (m&sup2;)<br>size (m)</th>"
         "<th>dT (K)<br>mean / peak</th><th>T (&deg;C)<br>min / mean / max<br>background</th>"
         "<th>Views</th><th>Snapshot</th></tr>";
    for (const auto& sa : d.anomalies) {
      const inspect::Anomaly& a = sa.anomaly;
      const QString name = QString("anomaly_%1.png").arg(a.id);
      h += "<tr id=\"anomaly-" + QString::number(a.id) + "\"><td align=\"center\"><b>" + QString::number(a.id) + "</b></td>";
      h += QString("<td><span class=\"%1\">%1</span><br>%2").arg(a.hot ? "hot" : "cold", inspect::surfaceClassName(a.surface));
      if (sa.accepted) h += "<br><b>accepted</b>";
      if (!sa.note.isEmpty()) h += "<br><i>" + esc(sa.note) + "</i>";
      h += "</td>";
      h += QString::asprintf("<td>%.2f<br>%.2f<br>%.2f</td><td>%.3f<br>%.2f &times; %.2f</td><td>%+.1f / %+.1f</td>",
                             a.centroid.x(), a.centroid.y(), a.centroid.z(), a.area_m2, a.length_m, a.width_m,
                             a.delta_mean_k, a.delta_peak_k);
      h += "<td>" + c(a.temp_min_k) + " / " + c(a.temp_mean_k) + " / " + c(a.temp_max_k) + "<br>" + c(a.background_k) +
           "</td><td>" + QString::number(a.views) + "</td><td>";
      if (!sa.snapshot.isNull()) {
        // At most 200 x 140 px, the image's own shape.
        const double k = std::min(200.0 / sa.snapshot.width(), 140.0 / sa.snapshot.height());
        h += QString("<img src=\"%1\" width=\"%2\" height=\"%3\" alt=\"anomaly %4\">")
                 .arg(src(sa.snapshot, name))
                 .arg(int(sa.snapshot.width() * k))
                 .arg(int(sa.snapshot.height() * k))
                 .arg(a.id);
      }
      else
        h += "no unhidden view";
      h += "</td></tr>";
    }
    h += "</table>";
  }
  h += "<h2>Temperature histogram</h2><img src=\"" + src(fig.histogram, "histogram.png") + "\" width=\"600\" alt=\"histogram\">";
  h += "<h2>Parameters</h2><table>";
  for (const auto& [k, v] : d.parameters) row(esc(k), esc(v));
  h += "</table><p style=\"font-size:9pt;color:#555\">Written by ThermoMap (thermomap-cli report).</p></body></html>";
  return h;
}

}  // namespace

QImage renderTrajectory(const SurveyData& d, QSize size) {
  if (d.trajectory_eval.est_positions_aligned.size() < 2) return {};
  plot::FigureOptions o;
  o.width = size.width();
  o.height = size.height();
  o.loop_edges = d.loop_edges;
  return plot::renderTrajectoryFigure(d.trajectory_eval, o);
}

QString surveyHtml(const SurveyData& d, bool embed_images) { return html(d, figures(d), embed_images); }

void writeSurveyReport(const std::string& path, const SurveyData& d) {
  plot::ensureGuiApplication();
  const QString file = QString::fromStdString(path);
  const QString ext = QFileInfo(file).suffix().toLower();
  if (ext != "pdf" && ext != "html" && ext != "htm")
    throw InputError(path + ": unknown report format '." + ext.toStdString() + "' (expected .pdf or .html)");
  const Figures fig = figures(d);
  if (ext != "pdf") {
    QFile f(file);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) throw InputError(path + ": cannot be written");
    const QByteArray bytes = html(d, fig, true).toUtf8();
    if (f.write(bytes) != bytes.size()) throw InputError(path + ": write failed");
    return;
  }
  QTextDocument doc;
  doc.addResource(QTextDocument::ImageResource, QUrl("plan.png"), fig.plan);
  doc.addResource(QTextDocument::ImageResource, QUrl("perspective.png"), fig.perspective);
  doc.addResource(QTextDocument::ImageResource, QUrl("histogram.png"), fig.histogram);
  if (!fig.trajectory.isNull()) doc.addResource(QTextDocument::ImageResource, QUrl("trajectory.png"), fig.trajectory);
  for (const auto& a : d.anomalies)
    if (!a.snapshot.isNull())
      doc.addResource(QTextDocument::ImageResource, QUrl(QString("anomaly_%1.png").arg(a.anomaly.id)), a.snapshot);
  doc.setHtml(html(d, fig, false));
  QPdfWriter pdf(file);
  pdf.setPageSize(QPageSize(QPageSize::A4));
  pdf.setPageMargins(QMarginsF(12, 12, 12, 12), QPageLayout::Millimeter);
  pdf.setResolution(96);  // the HTML's pixel sizes as on a screen: 700 px is the printable width of A4
  pdf.setTitle(d.title);
  pdf.setCreator("ThermoMap");
  doc.setPageSize(QSizeF(pdf.width(), pdf.height()));
  doc.print(&pdf);
  QFileInfo info(file);
  if (!info.exists() || info.size() == 0) throw InputError(path + ": cannot be written");
}

}  // namespace thermomap::report
