#pragma once
// The survey report: what a crew hands the client. A summary of the survey (session, date, sensors, duration,
// path, calibration and tracking quality), the trajectory figure (plot/: against the ground truth where there is
// one, with the loop closures), a plan view and a perspective view of the temperature map with
// the anomalies numbered, a row per anomaly with its keyframe snapshot, the temperature histogram and the
// object and detection parameters used. Written with Qt's own tools (QTextDocument; QPdfWriter for PDF; an
// HTML file with its images embedded), so it opens on a machine without ThermoMap. Outside core/ (Qt GUI).
#include <QImage>
#include <QSize>
#include <QString>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/inspect/anomaly.h"

namespace thermomap::report {

struct SurveyAnomaly {
  inspect::Anomaly anomaly;
  QImage snapshot;  // the keyframe snapshot with the outline (may be null: no view)
  bool accepted = false;  // confirmed by the inspector (GUI)
  QString note;           // the inspector's note, printed under the class
};

struct SurveyData {
  QString title = "Thermographic survey";
  QString session, result_dir, recorded, generated;  // dates as text
  QString camera, lidar;
  double duration_s = 0, path_length_m = 0;
  int frames = 0, keyframes = 0;
  QString calibration_quality, tracking_quality;  // sentences
  std::vector<Eigen::Vector3f> map_xyz;           // the map (subsampled), world frame
  std::vector<float> map_temp_k;                  // NaN = no temperature
  std::vector<Eigen::Vector3d> trajectory;        // camera positions
  // The trajectory figure's data: the evaluation against the ground truth, or the estimate alone
  // (trajectoryWithoutReference); empty: no figure. Loop closures as the estimate's keyframe positions.
  EvalResult trajectory_eval;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loop_edges;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();   // the map's up (inspect::mapUpDirection)
  std::vector<SurveyAnomaly> anomalies;
  std::vector<std::pair<QString, QString>> parameters;  // object and detection parameters, as shown
};

// The figures (also used by the GUI). Colours: iron over the map's 2..98 % range.
QImage renderPlanView(const SurveyData& d, QSize size);
QImage renderPerspectiveView(const SurveyData& d, QSize size);
QImage renderTemperatureHistogram(const SurveyData& d, QSize size);
QImage renderTrajectory(const SurveyData& d, QSize size);  // null without trajectory_eval

// The whole report as HTML; images either embedded (data: URIs) or referenced by name for QTextDocument
// resources ("trajectory.png", "plan.png", "perspective.png", "histogram.png", "anomaly_N.png").
QString surveyHtml(const SurveyData& d, bool embed_images);
// .pdf (A4, QPdfWriter) or .html (one file, images embedded) by the extension; InputError naming the file
// when the extension is another or the file cannot be written. Creates a QGuiApplication (offscreen) when
// the program has none (the CLI).
void writeSurveyReport(const std::string& path, const SurveyData& d);

}  // namespace thermomap::report
