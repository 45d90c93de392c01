// Inspections of saved runs: the map as an inspection samples it, detection, evaluation against the truth.
#include "thermomap/engine/inspection.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "thermomap/engine/inspect_params.h"
#include "thermomap/io/types.h"

namespace thermomap {

namespace fs = std::filesystem;

namespace {

PoseTrajectory storeTrajectory(const MapStore& store) {
  std::vector<TimedPose> poses = store.trajectory();
  if (poses.empty()) poses = store.keyframePoses();
  return stampedTrajectory(poses);
}

// The map frame into the truth's from whole poses (orientations too): the chordal mean of R_ref R_est^T, then
// the mean offset. A position-only fit (Umeyama, the ATE's) leaves the roll about a straight path (a tunnel)
// free, which swings the walls by decimetres although the path agrees to centimetres.
SE3 poseAlignment(const std::vector<std::pair<std::size_t, std::size_t>>& pairs, const PoseTrajectory& ref,
                  const PoseTrajectory& est) {
  if (pairs.empty()) return SE3();
  Mat3 M = Mat3::Zero();
  for (const auto& [i, j] : pairs) M += ref[i].pose.rotation() * est[j].pose.rotation().transpose();
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Mat3 D = Mat3::Identity();
    D(2, 2) = -1;
    R = svd.matrixU() * D * svd.matrixV().transpose();
  }
  Vec3 t = Vec3::Zero();
  for (const auto& [i, j] : pairs) t += ref[i].pose.translation() - R * est[j].pose.translation();
  return SE3(SO3(R), t / double(pairs.size()));
}

SE3 poseAlignment(const PoseTrajectory& ref, const PoseTrajectory& est) {
  return poseAlignment(associateByTime(ref, est, 0.005), ref, est);
}

// Per detection, the map aligned to the truth around it: the keyframes that saw its centroid (in front of the
// camera, inside the image, within view range, less than 80 deg off the surface's normal) give a time span,
// widened by `margin_s` each side; the trajectory's poses in that span are aligned whole (as poseAlignment) to
// the truth's. A crew places an anomaly against the building around it, not in an absolute frame; this is the
// map's local error. A detection no keyframe saw, or a span with fewer than 3 poses, keeps the global transform.
std::vector<SE3> localAlignments(const MapBuilder& b, const std::vector<inspect::Anomaly>& dets,
                                 const PoseTrajectory& gt, const PoseTrajectory& est, const SE3& global,
                                 double view_range_m, double margin_s) {
  const auto pairs = associateByTime(gt, est, 0.005);
  const auto views = b.keyframeViews();
  const PinholeRadTan& cam = b.camera();
  const double cos_max = std::cos(80.0 * M_PI / 180.0);
  std::vector<SE3> out(dets.size(), global);
  for (std::size_t k = 0; k < dets.size(); ++k) {
    const inspect::Anomaly& a = dets[k];
    double t0 = 1e300, t1 = -1e300;
    for (const auto& v : views) {
      if (!v.frame) continue;
      const Vec3 c = v.T_world_cam->translation();
      const double dist = (a.centroid - c).norm();
      if (dist > view_range_m || dist < 0.2) continue;
      if (std::abs(a.normal.dot(c - a.centroid)) / dist < cos_max) continue;
      const auto uv = cam.project(v.T_world_cam->inverse() * a.centroid, 0.2);
      if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() >= cam.width || uv->y() >= cam.height) continue;
      const double t = double(v.frame->stamp_ns) * 1e-9;
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
    }
    if (t0 > t1) continue;
    std::vector<std::pair<std::size_t, std::size_t>> span;
    for (const auto& pr : pairs) {
      const double t = est[pr.second].stamp_s;
      if (t >= t0 - margin_s && t <= t1 + margin_s) span.push_back(pr);
    }
    if (span.size() >= 3) out[k] = poseAlignment(span, gt, est);
  }
  return out;
}

// Spread of the path across its main direction (sqrt of the second eigenvalue of the positions' covariance).
double lateralSpreadM(const std::vector<Vec3>& p) {
  if (p.size() < 3) return 0.0;
  Vec3 m = Vec3::Zero();
  for (const auto& x : p) m += x;
  m /= double(p.size());
  Mat3 C = Mat3::Zero();
  for (const auto& x : p) C += (x - m) * (x - m).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(C / double(p.size()));
  return std::sqrt(std::max(0.0, es.eigenvalues()[1]));
}

std::string existing(const std::string& path, const std::string& what) {
  if (!fs::exists(path)) throw InputError(path + ": " + what + " not found");
  return path;
}

}  // namespace

Inspection runInspection(const InspectionOptions& o, ParameterRegistry& reg, const inspect::InspectProgress& progress) {
  for (const auto& s : o.sets) reg.setAssignment(s, "--set");
  if (o.delta_k >= 0) reg.set("inspect.delta_k", std::to_string(o.delta_k), "--delta");
  if (o.min_area_m2 >= 0) reg.set("inspect.min_area_m2", std::to_string(o.min_area_m2), "--min-area");
  inspect::InspectParams params = inspectParamsFrom(reg);
  params.object.emissivity = o.emissivity;
  params.object.reflected_temp_k = o.reflected_c + kZeroCelsiusK;
  params.threads = o.threads;
  // Files first, before the long work.
  std::optional<inspect::AnomalyTruth> truth;
  if (!o.truth.empty()) truth = inspect::readAnomalyTruth(existing(o.truth, "anomaly truth file"));
  if (!o.poses.empty()) existing(o.poses, "pose file");
  if (!o.groundtruth.empty()) existing(o.groundtruth, "ground-truth trajectory");
  const std::string store_path = MapStore::pathIn(o.result_dir);
  if (!fs::exists(store_path))
    throw InputError(store_path + ": no map store (expected a result folder written by `thermomap-cli run`)");

  const auto t0 = std::chrono::steady_clock::now();
  Inspection r{MapStore::open(store_path), nullptr, params, {}, {}, false, 0, {}, std::move(truth), {}, {}, 0, {}};
  const auto calib = r.store.calibration();
  if (calib && !calib->radiometric)
    throw InputError(store_path + ": the map has no temperatures (8-bit non-radiometric camera: the map holds "
                                  "intensities), so it has no thermal anomalies");
  if (r.store.keyframeCount() == 0) throw InputError(store_path + ": the map store holds no keyframes");
  MapParams base;
  if (auto v = r.store.parameter("mapping.voxel_m")) base.voxel_m = std::stod(*v);
  r.builder = std::make_unique<MapBuilder>(mapBuilderFromStore(r.store, inspectMapParams(params, base)));
  if (!o.poses.empty()) {
    const PoseTrajectory gt = readTrajectory(o.poses, TrajectoryFormat::Tum);
    std::vector<std::pair<std::int64_t, SE3>> updates;
    const auto kfs = r.builder->keyframePoses();
    const auto ids = r.store.keyframeIds();
    // A run with the lag compensated holds each keyframe at the time its image shows (stamp - lag, its sweep
    // deskewed to it): the truth is taken there too, between its two poses around that time.
    const auto lag_param = r.store.parameter("tracking.image_lag_compensation");
    const double lag = (calib && lag_param && *lag_param == "true") ? imageLagS(*calib) : 0.0;
    for (std::size_t k = 0; k < kfs.size() && k < ids.size(); ++k) {
      const double t = double(kfs[k].stamp_ns) * 1e-9 - lag;
      auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, double s) { return p.stamp_s < s; });
      if (lag > 0 && it != gt.end() && it != gt.begin() && it->stamp_s - std::prev(it)->stamp_s < 0.1) {
        const StampedPose& a = *std::prev(it);
        const StampedPose& b = *it;
        const double span = b.stamp_s - a.stamp_s;
        updates.emplace_back(ids[k], span > 0 ? SE3::interpolate(a.pose, b.pose, (t - a.stamp_s) / span) : b.pose);
        continue;
      }
      const StampedPose* best = nullptr;
      if (it != gt.end()) best = &*it;
      if (it != gt.begin() && (!best || std::abs(std::prev(it)->stamp_s - t) < std::abs(best->stamp_s - t))) best = &*std::prev(it);
      if (best && std::abs(best->stamp_s - t) < 0.005) updates.emplace_back(ids[k], best->pose);
    }
    if (updates.empty())
      throw InputError(o.poses + ": no pose within 5 ms of a keyframe time (is it this session's groundtruth.tum?)");
    r.builder->updatePoses(updates);
    r.ground_truth_poses = true;
    r.reposed_keyframes = updates.size();
  }
  r.read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  r.anomalies = inspect::detectAnomalies(*r.builder, params, &r.report, progress);
  if (r.report.cells_with_temperature == 0)
    throw InputError(store_path + ": the map has no temperatures on its surfaces (no surface cell was seen by " +
                     std::to_string(params.min_views) + " keyframe views within " +
                     std::to_string(int(params.view_range_m)) + " m)");

  // The session's ground truth: the tracking figures and the frame of the planted anomalies.
  std::string gt_path = o.groundtruth;
  if (gt_path.empty() && !o.truth.empty()) {
    const fs::path p = fs::path(o.truth).parent_path() / "groundtruth.tum";
    if (fs::exists(p)) gt_path = p.string();
  }
  if (gt_path.empty()) {
    const fs::path p = fs::path(r.store.session()) / "groundtruth.tum";
    if (!r.store.session().empty() && fs::exists(p)) gt_path = p.string();
  }
  SE3 T_truth_map;
  if (!gt_path.empty()) {
    const PoseTrajectory gt = readTrajectory(gt_path, TrajectoryFormat::Tum);
    PoseTrajectory est = storeTrajectory(r.store);
    if (r.ground_truth_poses) {
      est = stampedTrajectory(r.builder->keyframePoses());
    }
    EvalOptions eo;
    eo.alignment = r.ground_truth_poses ? TrajectoryAlignment::None : TrajectoryAlignment::SE3;
    eo.max_dt_s = 0.005;
    r.tracking = evaluateTrajectory(gt, est, eo);
    T_truth_map = r.tracking->alignment.T;
    // A path that is nearly a line (a tunnel) leaves the position fit's roll free: align whole poses there.
    if (!r.ground_truth_poses && lateralSpreadM(r.tracking->ref_positions) < 1.0) T_truth_map = poseAlignment(gt, est);
  } else if (r.truth) {
    r.warning = "no groundtruth.tum beside " + o.truth + ": the map is compared with the truth unaligned";
  }
  if (r.truth) {
    inspect::EvalCriteria c;
    c.max_range_m = params.view_range_m;
    r.evaluation = inspect::evaluateAgainstTruth(r.anomalies, *r.truth, T_truth_map, c,
                                                 r.tracking ? r.tracking->path_length_m : -1);
    if (r.tracking && !r.ground_truth_poses) {
      const PoseTrajectory gt = readTrajectory(gt_path, TrajectoryFormat::Tum);
      const auto local = localAlignments(*r.builder, r.anomalies, gt, storeTrajectory(r.store), T_truth_map,
                                         params.view_range_m, kLocalMarginS);
      r.evaluation_local = inspect::evaluateAgainstTruth(r.anomalies, *r.truth, local, c, r.tracking->path_length_m);
    }
  }
  return r;
}

}  // namespace thermomap
