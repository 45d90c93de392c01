// The survey report's content from an inspection (see survey_data.h).
#include "thermomap/report/survey_data.h"

#include <QDateTime>
#include <QImage>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "thermomap/mapping/map_builder.h"

namespace thermomap::report {
namespace {

namespace fs = std::filesystem;

QString qs(const std::string& s) { return QString::fromStdString(s); }

// The true extrinsic of a simulated session (groundtruth_calibration.yaml's matrix), when there is one.
std::optional<SE3> trueExtrinsic(const std::string& session) {
  std::ifstream f(fs::path(session) / "groundtruth_calibration.yaml");
  if (!f) return std::nullopt;
  std::string line;
  while (std::getline(f, line)) {
    const auto k = line.find("matrix: [");
    if (k == std::string::npos) continue;
    std::vector<double> v;
    std::string body = line.substr(k + 9);
    for (char& ch : body)
      if (ch == ',' || ch == ']') ch = ' ';
    std::istringstream in(body);
    double x;
    while (in >> x) v.push_back(x);
    if (v.size() != 16) return std::nullopt;
    Mat3 R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = v[std::size_t(4 * i + j)];
    return SE3(SO3(R), Vec3(v[3], v[7], v[11]));
  }
  return std::nullopt;
}

}  // namespace

SurveyData surveyDataFrom(const Inspection& r, const std::string& result_dir) {
  SurveyData d;
  d.session = qs(r.store.session());
  d.result_dir = qs(fs::absolute(result_dir).string());
  d.generated = QDateTime::currentDateTimeUtc().toString("yyyy-MM-dd hh:mm 'UTC'");
  nlohmann::json run = nlohmann::json::object();
  if (std::ifstream f(fs::path(result_dir) / "report.json"); f) {
    try {
      f >> run;
    } catch (const std::exception&) {
      run = nlohmann::json::object();
    }
  }
  const auto poses = r.builder->keyframePoses();
  if (!poses.empty())
    d.recorded = QDateTime::fromMSecsSinceEpoch(poses.front().stamp_ns / 1000000, Qt::UTC).toString("yyyy-MM-dd hh:mm:ss 'UTC'");
  std::vector<TimedPose> traj = r.store.trajectory();
  if (traj.empty() || r.ground_truth_poses) traj = poses;
  for (std::size_t i = 0; i < traj.size(); ++i) {
    d.trajectory.push_back(traj[i].T_world_cam.translation());
    if (i) d.path_length_m += (d.trajectory[i] - d.trajectory[i - 1]).norm();
  }
  if (traj.size() > 1) d.duration_s = double(traj.back().stamp_ns - traj.front().stamp_ns) * 1e-9;
  d.duration_s = run.value("duration_s", d.duration_s);
  d.frames = run.value("frames", int(traj.size()));
  d.keyframes = int(r.store.keyframeCount());
  const auto calib = r.store.calibration();
  if (calib) {
    const auto& K = calib->camera;
    d.camera = QString::asprintf("%dx%d, %.1f x %.1f deg field of view, %s radiometry", K.width, K.height,
                                 2 * std::atan(0.5 * K.width / K.fx) * 180 / M_PI,
                                 2 * std::atan(0.5 * K.height / K.fy) * 180 / M_PI,
                                 calib->radiometry.mode == Radiometry::Mode::Planck ? "Planck" : "temperature-linear");
    const Vec3 t = calib->T_cam_lidar.translation();
    d.calibration_quality = QString::asprintf("T_cam_lidar t = [%.3f, %.3f, %.3f] m", t.x(), t.y(), t.z());
    if (const auto truth = trueExtrinsic(r.store.session())) {
      const SE3 e = truth->inverse() * calib->T_cam_lidar;
      d.calibration_quality += QString::asprintf("; against the simulator's truth %.1f cm, %.2f deg",
                                                 100 * e.translation().norm(), e.so3().log().norm() * 180 / M_PI);
    }
  }
  d.lidar = qs(run.value("source", std::string("Velodyne VLP-16 (from the session)")));
  if (r.tracking)
    d.tracking_quality = QString::asprintf("%s poses; ATE %.3f m RMSE (%.2f %% of %.0f m), max %.3f m against the ground truth",
                                           r.ground_truth_poses ? "ground-truth" : "tracked", r.tracking->ape.rmse,
                                           r.tracking->ape_percent(), r.tracking->path_length_m, r.tracking->ape.max);
  else
    d.tracking_quality = "tracked poses; no ground truth for this session";
  const std::vector<LoopEdge> loops = r.store.loopEdges();
  if (loops.size()) d.tracking_quality += QString(", %1 loop closures").arg(loops.size());
  // The trajectory figure: against the ground truth where there is one, else the path alone.
  if (r.tracking) {
    d.trajectory_eval = *r.tracking;
  } else {
    d.trajectory_eval = trajectoryWithoutReference(stampedTrajectory(traj));
  }
  if (!r.ground_truth_poses) {  // the loops join keyframes of the tracked trajectory
    std::map<std::int64_t, Vec3> at;
    const auto ids = r.store.keyframeIds();
    const auto kf = r.store.keyframePoses();
    for (std::size_t i = 0; i < std::min(ids.size(), kf.size()); ++i) at[ids[i]] = kf[i].T_world_cam.translation();
    for (const LoopEdge& e : loops)
      if (at.count(e.from_id) && at.count(e.to_id)) d.loop_edges.emplace_back(at[e.from_id], at[e.to_id]);
  }
  d.up = inspect::mapUpDirection(*r.builder);
  const ThermoCloud cloud = r.builder->build();
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 400000);
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    d.map_xyz.push_back(cloud.xyz[i]);
    d.map_temp_k.push_back(cloud.temp_k[i]);
  }
  for (const auto& a : r.anomalies) {
    const inspect::Snapshot s = inspect::renderSnapshot(*r.builder, a, r.params, 240);
    QImage img;
    if (!s.empty()) img = QImage(s.rgb.data(), s.width, s.height, 3 * s.width, QImage::Format_RGB888).copy();
    SurveyAnomaly sa;
    sa.anomaly = a;
    sa.snapshot = img;
    d.anomalies.push_back(std::move(sa));
  }
  const auto& p = r.params;
  d.parameters = {{"Emissivity", QString::number(p.object.emissivity)},
                  {"Reflected temperature", QString::asprintf("%.1f °C", p.object.reflected_temp_k - kZeroCelsiusK)},
                  {"Anomaly threshold (inspect.delta_k)", QString::asprintf("%.2f K", p.delta_k)},
                  {"Minimum area (inspect.min_area_m2)", QString::asprintf("%.3f m²", p.min_area_m2)},
                  {"Maximum area (inspect.max_area_m2)", QString::asprintf("%.1f m²", p.max_area_m2)},
                  {"Background radius (inspect.background_radius_m)", QString::asprintf("%.2f m", p.background_radius_m)},
                  {"Surface cell (inspect.cell_m)", QString::asprintf("%.3f m", p.cell_m)},
                  {"View range (inspect.view_range_m)", QString::asprintf("%.0f m", p.view_range_m)},
                  {"Views per cell (inspect.min_views)", QString::number(p.min_views)},
                  {"Gap closed between rings (inspect.fill_gap_m, inspect.ring_spacing_deg)",
                   QString::asprintf("2 x max(%.2f m, range x %.1f deg)", p.fill_gap_m, p.ring_spacing_deg)},
                  {"Inspected surfaces", QString::asprintf("%zu pieces, %.0f m² observed of %.0f m²", r.report.surfaces,
                                                           r.report.observed_area_m2, r.report.surface_area_m2)}};
  return d;
}

}  // namespace thermomap::report
