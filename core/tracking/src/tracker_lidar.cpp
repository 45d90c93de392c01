// The LiDAR side of Tracker: the sweep against its keyframe's (lidarPrior), the local LiDAR map and the
// geometric term of the joint alignment, the geometry-only solve, and the fusion with the motion model.
#include <algorithm>
#include <cmath>

#include "thermomap/tracking/surface_points.h"
#include "tracker_impl.h"

namespace thermomap {

CameraPoints surfacePoints(const LidarScan& scan, const CameraPoints& points, const JointParams& P) {
  if (points.size() != scan.points.size()) return points;
  int rings = 0;
  for (const auto& lp : scan.points) rings = std::max(rings, int(lp.ring) + 1);
  // A cloud without rings (one ring, no firing order) has no neighbours to test: all its points are kept.
  if (rings <= 1) return points;
  constexpr int kBins = 1800;  // 0.2 deg, a VLP-16's firing step at 10 Hz
  auto binOf = [](float az) {
    const int b = int(std::floor(az * (kBins / 360.f)));
    return ((b % kBins) + kBins) % kBins;
  };
  std::vector<int> table(std::size_t(rings) * kBins, -1);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& lp = scan.points[i];
    if (lp.range_m > 0 && lp.return_index == 0) table[std::size_t(lp.ring) * kBins + std::size_t(binOf(lp.azimuth_deg))] = int(i);
  }
  const std::vector<Eigen::Vector3f> normals =
      P.surface_near_continuity ? std::vector<Eigen::Vector3f>() : ringNormals(scan, points, P);
  constexpr float kNearM = 4.0f;
  CameraPoints out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& lp = scan.points[i];
    if (lp.range_m <= 0 || lp.return_index != 0) continue;
    const int b = binOf(lp.azimuth_deg);
    const float gap = 0.03f * lp.range_m + 0.05f;
    // Continued on both sides (a cloud's spurious ranges are independent beam to beam: one side often agrees).
    auto side = [&](int dir) {
      for (int k = 1; k <= 3; ++k) {
        const int j = table[std::size_t(lp.ring) * kBins + std::size_t(((b + dir * k) % kBins + kBins) % kBins)];
        if (j >= 0 && j != int(i)) return (points[std::size_t(j)] - points[i]).norm() <= gap;
      }
      return false;
    };
    // Near the rig (where a cloud's spurious returns are) only a plane of the ring-to-ring neighbours counts.
    const bool continued =
        lp.range_m > kNearM || P.surface_near_continuity ? side(1) && side(-1) : normals[i].squaredNorm() > 0;
    if (continued) out.push_back(points[i]);
  }
  return out;
}


using tracking_detail::GaussPrior;
using tracking_detail::horizontalMarginal;
using tracking_detail::rotationDeg;
using tracking_detail::setPrior;

// While the LiDAR carries the frames: the map of its last sweeps (lidar_map_sweeps), once there are a few of them,
// and (lidar_map_anchor) unless the keyframes' map is anchored: at least as many sweeps, one of them an image-tracked
// keyframe's. Once chosen, the carried map is kept for the rest of the carried run.
bool Tracker::Impl::carriedMapDue() {
  constexpr std::size_t kMinCarried = 5;
  if (P.lidar_map_sweeps <= 0 || carried_sweeps.size() < kMinCarried) return false;
  // A sweep that leaves a direction to the motion model (a straight tunnel's axis) cannot be held by the anchor
  // there: the carried map, consistent with the carried poses, is taken (tunnel-long, 60 s: 0.98 % without this
  // rule, 0.27 % with it, docs/tracking-lidar.md, session 12).
  if (!P.lidar_map_anchor || carried_map_run || carried_degenerate) return carried_map_run = true;
  // An image-tracked keyframe among the map's: its pose is the image's, in every direction, and the keyframes'
  // map stays anchored to it. The carried sweeps' map follows the carried poses, and what their solve leaves weak
  // (a tunnel's axis) it keeps: it drifts with them (the horseshoe tunnel's end, 60 s seed 3: 0.18 m along the
  // axis over 6 s of textureless keyframes, docs/tracking-lidar.md, session 12).
  // A keyframes' map of fewer sweeps is thinner than the carried one: a VLP-16's floor rings are lines in one or
  // two sweeps (building-stairs, carried from its first image-tracked second on: 0.26 % with the keyframes' map,
  // 0.195 % without, docs/tracking-lidar.md, session 12).
  int n = 0;
  bool image_tracked = false;
  for (auto it = keyframes.rbegin(); it != keyframes.rend() && n < P.joint.map_keyframes; ++it) {
    if (!(*it)->sweep || (P.deskew && !deskewed_kf.count((*it)->id))) continue;
    ++n;
    image_tracked = image_tracked || !carried_kf.count((*it)->id);
  }
  return carried_map_run = !(image_tracked && n >= int(kMinCarried));
}

// A new local map for the current keyframe, current from frame `due` (built on the worker unless
// joint.map_lag_frames is 0).
void Tracker::Impl::requestLocalMap(std::uint64_t due) {
  if (!usesLocalMap() || !current_kf) return;
  tracking_detail::LocalMapWorker::Sweeps sweeps;
  // With the joint alignment too (its LiDAR-carried frames: textureless keyframes, blackouts).
  const bool carried = carriedMapDue();
  if (carried) {
    sweeps = carried_sweeps;
  } else {
    for (auto it = keyframes.rbegin(); it != keyframes.rend() && int(sweeps.size()) < P.joint.map_keyframes; ++it)
      if ((*it)->sweep && (!P.deskew || deskewed_kf.count((*it)->id))) sweeps.push_back({(*it)->T_world_cam, (*it)->sweep});
    // Nearest map: the first (skewed) sweep is the map until there is another, as a LiDAR-only odometry has it.
    if (sweeps.empty() && P.joint.nearest_map && current_kf->sweep)
      sweeps.push_back({current_kf->T_world_cam, current_kf->sweep});
    std::reverse(sweeps.begin(), sweeps.end());
  }
  local_map.request(std::move(sweeps), current_kf->T_world_cam, current_kf->id, P.joint.map_lag_frames > 0 ? due : 0,
                    P.joint, P.icp, calib.T_cam_lidar,
                    P.joint.map_lag_frames > 0 ? runner : tracking_detail::LocalMapWorker::Runner(), carried);
}

void Tracker::Impl::noteCarriedSweep(bool carried_fresh, bool image_tracked, const SE3& T_world_cam) {
  if (!P.lidar_scan_to_map || P.lidar_map_sweeps <= 0) return;
  if (!carried_fresh) {
    // An image-tracked frame ends the run: the next carried stretch starts again from the keyframes' map.
    if (image_tracked) {
      carried_sweeps.clear();
      carried_map_run = false;
      carried_degenerate = false;
    }
    return;
  }
  if (!jq_whole) return;
  carried_sweeps.push_back({T_world_cam, jq_whole});
  if (int(carried_sweeps.size()) > P.lidar_map_sweeps) carried_sweeps.erase(carried_sweeps.begin());
  // The keyframes' map (anchored) is rebuilt at each new keyframe only.
  if (P.lidar_map_anchor && !carriedMapDue()) return;
  requestLocalMap(frame_no - 1 + std::uint64_t(std::max(P.joint.map_lag_frames, 1)));
}

// The geometric term of this frame (null without a sweep or a local map). `fresh`: the sweep is new.
// `planes`: with the sweep's floor and ceiling points (joint.ring_planes). `surface`: its surface points as the
// query points, where there are (joint alignment with lidar_scan_to_map and lidar_surface_points).
std::unique_ptr<GeometricTerm> Tracker::Impl::jointTerm(const ThermalFrame& frame, const LidarScanPtr& scan, bool& fresh,
                                                        bool planes, bool surface, bool interpolate) {
  fresh = false;
  if (!usesLocalMap() || !scan || scan->points.empty() || !current_kf) return nullptr;
  const std::shared_ptr<const LocalLidarMap>& map = local_map.current();
  if (!map) return nullptr;
  if (!(have_jq && jq_index == scan->index && jq_scan_stamp == scan->stamp_ns && jq_ptr == scan.get())) {
    have_jq = true;
    jq_index = scan->index;
    jq_scan_stamp = scan->stamp_ns;
    jq_ptr = scan.get();
    jq_t0 = frame.stamp_ns;
    jq_velocity = P.deskew ? velocity : Vec6::Zero();
    fresh = true;
    DepthSamplingParams whole = P.depth;
    whole.min_depth_m = -1e30;
    auto whole_pts = std::make_shared<CameraPoints>(lidarToCamera(*scan, calib.T_cam_lidar,
                                                                  P.deskew ? velocity : Vec6::Zero(), frame.stamp_ns,
                                                                  lidar_offset_ns, whole));
    const CameraPoints& pts = *whole_pts;
    jq_whole = std::move(whole_pts);
    jq_surface_pts.clear();
    jq_surface_nrm.clear();
    jq_surface_done = true;
    if (P.joint.nearest_map && !P.joint.enabled && P.lidar_surface_points) {
      // The fallback's query points are returns on a surface: the spurious near returns of steam or smoke move
      // with the rig, and matched to the map's they pin the pose to the last keyframe's (measured: the
      // LiDAR-carried frames stop in tunnel-blackout's cloud).
      sweepQueryPointsNearest(surfacePoints(*scan, pts, P.joint), P.joint, P.icp.min_range_m, P.icp.max_range_m, jq_pts, jq_nrm);
    } else if (P.joint.nearest_map) {
      sweepQueryPointsNearest(pts, P.joint, P.icp.min_range_m, P.icp.max_range_m, jq_pts, jq_nrm);
      // The frames the LiDAR carries (textureless keyframes, blackouts) take the surface points, as the fallback
      // without the joint alignment does: in tunnel-blackout's steam the whole sweep's spurious near returns held
      // the carried pose back (60 s: 24.6 % with them, 0.12 % without); the image-tracked frames keep the whole sweep.
      // Selected the first time a carried frame asks for them (below): most sweeps serve image-tracked frames only.
      jq_surface_done = !(P.lidar_scan_to_map && P.lidar_surface_points);
    } else {
      sweepQueryPoints(*scan, pts, P.joint, P.icp.min_range_m, P.icp.max_range_m, jq_pts, jq_nrm);
    }
    jq_kind.assign(jq_pts.size(), -1);
    jq_planes_done = !P.joint.ring_planes || P.joint.nearest_map;
    if (!jq_planes_done) jq_sweep = pts;
  }
  // The sweep's floor and ceiling (ring-to-ring planes), matched to the local map's: fitted the first time a
  // frame wants them (most frames do not), on the sweep as deskewed for its first frame.
  if (planes && !jq_planes_done) {
    appendPlaneQueryPoints(jq_sweep, calib.T_cam_lidar, P.joint.ring_plane, P.joint.plane_points, jq_pts, jq_nrm,
                           jq_kind);
    jq_planes_done = true;
    jq_sweep = CameraPoints();
  }
  if (surface && !jq_surface_done) {
    sweepQueryPointsNearest(surfacePoints(*scan, *jq_whole, P.joint), P.joint, P.icp.min_range_m, P.icp.max_range_m,
                            jq_surface_pts, jq_surface_nrm);
    jq_surface_done = true;
  }
  const bool use_surface = surface && !jq_surface_pts.empty();
  const std::vector<Eigen::Vector3d>& qp = use_surface ? jq_surface_pts : jq_pts;
  const std::vector<Eigen::Vector3d>& qn = use_surface ? jq_surface_nrm : jq_nrm;
  if (int(qp.size()) < P.joint.min_matched) return nullptr;
  // The query points used (those on a floor or ceiling only with `planes`) and their plane kinds; `moved` gives
  // them moved by D.
  std::vector<std::size_t> used;
  std::vector<int> kinds;
  used.reserve(qp.size());
  kinds.reserve(qp.size());
  for (std::size_t i = 0; i < qp.size(); ++i) {
    const int kind = use_surface ? -1 : jq_kind[i];
    if (kind >= 0 && !planes) continue;
    used.push_back(i);
    kinds.push_back(kind);
  }
  auto moved = [&](const SE3& D, std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& n) {
    const Eigen::Matrix3d R = D.rotation();
    q.reserve(used.size());
    n.reserve(used.size());
    for (const std::size_t i : used) {
      q.push_back(D * qp[i]);
      n.push_back(R * qn[i]);
    }
  };
  // The sweep deskewed to the first frame that used it, moved on to this frame with the motion model.
  std::vector<Eigen::Vector3d> q, n;
  moved(SE3::exp(velocity * (double(frame.stamp_ns - jq_t0) * 1e-9)).inverse(), q, n);
  // JointParams::sweep_interpolation: the sweep at its middle, on the pose interpolated between the previous
  // frame's and this one's, where its middle is far enough past the previous frame (s >= interp_min_s).
  double s_mid = 0;
  std::int64_t mid_ns = 0;
  if (interpolate && P.joint.sweep_interpolation && have_last && frame.stamp_ns > last_stamp_ns) {
    mid_ns = (scan->stamp_ns + scan->end_stamp_ns) / 2 - lidar_offset_ns;
    s_mid = double(mid_ns - last_stamp_ns) / double(frame.stamp_ns - last_stamp_ns);
    if (!(s_mid >= P.joint.interp_min_s && s_mid <= P.joint.interp_max_s)) s_mid = 0;
  }
  // The normals this frame's queries will reach, computed on the worker meanwhile (the same poses whoever
  // computes them: docs/tracking-speed.md, session 14), at the predicted pose in the map's frame.
  if (P.joint.map_lag_frames > 0 && local_map.aheadWanted(scan->index, runner)) {
    const SE3 T_map_cam = map->T_world_map.inverse() * predict(frame.stamp_ns);
    std::vector<Eigen::Vector3f> ahead;
    ahead.reserve(q.size());
    for (std::size_t i = 0; i < q.size(); ++i)
      if (kinds[i] < 0) ahead.push_back((T_map_cam * q[i]).cast<float>());
    local_map.ahead(std::move(ahead), scan->index, runner);
  }
  std::unique_ptr<GeometricTerm> term;
  if (s_mid > 0) {
    // Deskewed to jq_t0 with jq_velocity: the same velocity takes it on to the middle. The points moved to this
    // frame stay with the term for the geometry-only solves (GeometricTerm::clearInterpolation).
    std::vector<Eigen::Vector3d> q_mid, n_mid;
    moved(SE3::exp(jq_velocity * (double(mid_ns - jq_t0) * 1e-9)).inverse(), q_mid, n_mid);
    term = std::make_unique<GeometricTerm>(map->matcher(), std::move(q_mid), std::move(n_mid), P.joint, &map->large,
                                           std::move(kinds));
    term->setInterpolation(T_world_last.inverse() * map->T_world_map, s_mid, std::move(q), std::move(n));
  } else {
    term = std::make_unique<GeometricTerm>(map->matcher(), std::move(q), std::move(n), P.joint, &map->large,
                                           std::move(kinds));
  }
  // The aligner's unknown is T_cur_kf; the map may still be an earlier keyframe's (until its successor is due).
  term->setOffset(current_kf->T_world_cam.inverse() * map->T_world_map);
  return term;
}

// The geometry alone (the image has no usable texture), with a weak constant-velocity prior for the directions
// the planes leave open. True when the sweep matched the map well enough and the pose is plausible.
bool Tracker::Impl::alignGeometryOnly(GeometricTerm& geo, const Keyframe& kf, const TrackingFrame& tf, const SE3& T_pred,
                                      const SE3& X_init, std::int64_t stamp_ns, AlignmentResult& out_res,
                                      bool carried) {
  AlignmentParams a = trackParams();
  applyJoint(a, &geo);
  geo.setTransport(0, 0);  // the sweep alone: no transport covariance (that is for the joint solve with the image)
  geo.clearInterpolation();  // nor the interpolated pose: the motion prior is on this frame's
  // The frames the LiDAR carries and the NUC freezes: each its own floor of the cut-off (JointParams).
  geo.setTukeyMin(carried ? P.joint.geometry_only_tukey_min_m : P.joint.freeze_tukey_min_m);
  a.photometric_weight = 0;
  a.finest_gnc_nu = 0;
  a.affine = false;
  a.coarsest_level = std::min(a.coarsest_level < 0 ? 1 : a.coarsest_level, 1);
  const double dt = std::max(double(stamp_ns - last_stamp_ns) * 1e-9, 1e-3);
  const double sw = 30.0 * M_PI / 180.0 * dt, sv = (0.5) * dt;
  Mat6 motion = Mat6::Zero();
  for (int k = 0; k < 3; ++k) {
    motion(k, k) = 1.0 / (sw * sw);
    motion(k + 3, k + 3) = 1.0 / (sv * sv);
  }
  const SE3 X_pred = T_pred.inverse() * kf.T_world_cam;
  AlignmentResult r;
  if (P.joint.nearest_map) {
    // A scan-to-local-map ICP: re-associated at every iteration (nearest neighbours move with the pose).
    // The directions the sweep leaves open (a tunnel's axis) follow the prediction alone (lidar_degeneracy_ratio).
    // The carried frames' first, wide pass (JointParams::geometry_only_wide_m): the height comes back from an
    // off prediction.
    const GeometrySolve gs = solveGeometryCarried(geo, X_init, X_pred, motion, P.joint.icp_iterations,
                                                  P.lidar_degeneracy_ratio, carried ? P.joint.geometry_only_wide_m : 0.0);
    r.ok = gs.ok, r.T_cam_world = gs.X, r.iterations = gs.iterations;
    geo_only_degenerate = gs.degenerate;
    r.geo_matched = gs.matched, r.geo_points = geo.points(), r.geo_sigma = gs.sigma, r.geo_information = gs.information;
  } else {
    setPrior(a, {GaussPrior{X_pred, motion}});
    r = aligner.align(*kf.reference, tf.pyramid, X_init, kf_affine[kf.id], a, false);
  }
  if (!r.ok || r.geo_matched < 0.25 * r.geo_points) return false;
  const SE3 T_world_cam = kf.T_world_cam * r.T_cam_world.inverse();
  if ((T_pred.inverse() * T_world_cam).translation().norm() > P.fail_max_deviation_m) return false;
  out_res = std::move(r);
  return true;
}

// The LiDAR's constraint on this frame's T_cam_kf (X) as a Gaussian (X_icp, H_icp). A sweep not aligned
// before is aligned point to plane to the keyframe's sweep from the prediction; a sweep already aligned for
// an earlier frame (a sweep serves about three frames) gives that result moved on by the motion model, with
// half the information. `stale` says the latter.
// `for_fallback`: called for the LiDAR fallback alone (tracking.lidar_alignment off).
bool Tracker::Impl::lidarPrior(const ThermalFrame& frame, const LidarScanPtr& scan, const Keyframe& kf, const SE3& T_pred,
                               SE3& X_icp, Mat6& H_icp, bool& stale, TrackResult& out, bool for_fallback) {
  stale = false;
  if (!(P.lidar_alignment || (for_fallback && P.lidar_fallback)) || !scan || !kf.sweep || scan->points.empty())
    return false;
  if (have_icp_scan && last_icp_scan == scan->index && last_icp_scan_stamp == scan->stamp_ns &&
      last_icp_scan_ptr == scan.get()) {
    stale = true;
    if (!icp_cached) return false;
    const double dt = double(frame.stamp_ns - icp_stamp_ns) * 1e-9;
    const SE3 T_world_cam = T_world_icp * SE3::exp(velocity * dt);
    X_icp = T_world_cam.inverse() * kf.T_world_cam;
    H_icp = 0.5 * H_icp_cached;  // the left perturbation of T_cam_world: the same for any keyframe
    H_icp_full = 0.5 * H_icp_full_cached;
    return true;
  }
  have_icp_scan = true;
  last_icp_scan = scan->index;
  last_icp_scan_stamp = scan->stamp_ns;
  last_icp_scan_ptr = scan.get();
  icp_cached = false;
  if (planes_kf != kf.id || !planes) {
    planes = std::make_shared<LidarPlaneMap>(*kf.sweep, P.icp);
    planes_kf = kf.id;
  }
  DepthSamplingParams whole = P.depth;
  whole.min_depth_m = -1e30;
  const CameraPoints src = lidarToCamera(*scan, calib.T_cam_lidar, P.deskew ? velocity : Vec6::Zero(),
                                         frame.stamp_ns, lidar_offset_ns, whole);
  const SE3 Y0 = kf.T_world_cam.inverse() * T_pred;  // T_kf_cur
  LidarIcpResult icp = alignToPlanes(*planes, src, Y0, P.icp);
  // After a freeze or a lost frame the prediction can be tens of degrees off (a turn during a NUC): the
  // 360-degree sweep then re-finds the heading from a fan of yaw hypotheses about the LiDAR's axis, and the
  // gate against the prediction is widened.
  const double gate_scale = uncertain_prediction ? 4.0 : 1.0;
  if (uncertain_prediction) {
    const Vec3 up = calib.T_cam_lidar.rotation() * Vec3::UnitZ();
    for (int k = -6; k <= 6; ++k) {
      if (k == 0) continue;
      const SE3 Yk = Y0 * SE3(SO3::exp(up * (k * 10.0 * M_PI / 180.0)), Vec3::Zero());
      const LidarIcpResult r = alignToPlanes(*planes, src, Yk, P.icp);
      if (r.ok && (!icp.ok || r.matched > icp.matched * 1.05 ||
                   (r.matched >= icp.matched * 0.95 && r.rms_m < icp.rms_m)))
        icp = r;
    }
  }
  if (!icp.ok || icp.matched < P.lidar_min_matched_ratio * icp.used) return false;
  const SE3 dev = Y0.inverse() * icp.T_target_source;
  const bool near = dev.translation().norm() <= gate_scale * P.lidar_max_deviation_m &&
                    rotationDeg(dev) <= gate_scale * P.lidar_max_deviation_deg;
  // A sweep that fits its keyframe tightly (most points on planes, centimetre residuals) overrules a
  // prediction it contradicts: then it is the prediction (or the last frame) that went wrong.
  const bool confident = icp.matched >= 0.5 * icp.used && icp.rms_m <= P.icp.final_distance_m * 0.2 &&
                         dev.translation().norm() <= 4 * P.lidar_max_deviation_m &&
                         rotationDeg(dev) <= 6 * P.lidar_max_deviation_deg;
  if (!near && confident) uncertain_prediction = true;
  if (!near && !confident) return false;
  X_icp = icp.T_target_source.inverse();  // T_cur_kf, the aligner's unknown
  // X = Y^-1: a left perturbation e of X is -Ad_Y e of Y.
  const Mat6 A = icp.T_target_source.adjoint();
  H_icp_full = A.transpose() * icp.information * A;
  H_icp_full_cached = H_icp_full;
  H_icp = P.lidar_weight * H_icp_full;
  if (P.lidar_horizontal_only) H_icp = horizontalMarginal(H_icp, calib.T_cam_lidar);
  icp_cached = true;
  T_world_icp = kf.T_world_cam * icp.T_target_source;
  icp_stamp_ns = frame.stamp_ns;
  H_icp_cached = H_icp;
  out.lidar_aligned = true;
  out.lidar_matched = icp.matched;
  return true;
}

// T_cam_kf from the LiDAR's constraint (X_icp, H_icp) and the constant-velocity prediction T_pred, whose
// uncertainty grows with the time since the last pose (at least 0.5 m/s and 30 deg/s): the LiDAR wins in the
// directions it observes, the prediction in the others.
SE3 Tracker::Impl::fuseWithMotion(std::int64_t stamp_ns, const SE3& T_pred, const Keyframe& kf, const SE3& X_icp,
                                  const Mat6& H_icp, const std::vector<GaussPrior>& extra) const {
  const double dt = std::max(double(stamp_ns - last_stamp_ns) * 1e-9, 1e-3);
  const double sw = std::max(P.motion_prior_sigma_degps, 30.0) * M_PI / 180.0 * dt;
  const double sv = std::max(P.motion_prior_sigma_mps, 0.5) * dt;
  Mat6 motion = Mat6::Zero();
  for (int k = 0; k < 3; ++k) {
    motion(k, k) = 1.0 / (sw * sw);
    motion(k + 3, k + 3) = 1.0 / (sv * sv);
  }
  AlignmentParams tmp;
  std::vector<GaussPrior> priors = {GaussPrior{T_pred.inverse() * kf.T_world_cam, motion}, GaussPrior{X_icp, H_icp}};
  priors.insert(priors.end(), extra.begin(), extra.end());
  setPrior(tmp, priors);
  return tmp.prior_center;
}

}  // namespace thermomap
