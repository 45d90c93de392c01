#include "thermomap/tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "lidar_priors.h"
#include "local_map_worker.h"

namespace thermomap {

namespace {
constexpr double kRadToDeg = 57.29577951308232;

double rotationDeg(const SE3& T) { return T.so3().log().norm() * kRadToDeg; }

using tracking_detail::GaussPrior;
using tracking_detail::horizontalMarginal;
using tracking_detail::nonHorizontalHold;
using tracking_detail::setPrior;
using tracking_detail::threadCpuMs;
}  // namespace

struct Tracker::Impl {
  RigCalibration calib;
  TrackerParams P;
  DirectAligner aligner;
  TrackingFrame work;                // reused for every frame
  std::vector<KeyframePtr> keyframes;
  std::map<int, Affine> kf_affine;   // latest affine of the current frame w.r.t. each keyframe
  std::shared_ptr<Keyframe> current_kf;

  bool have_last = false;
  SE3 T_world_last;
  std::int64_t last_stamp_ns = 0;
  Vec6 velocity = Vec6::Zero();      // body twist per second
  ThermalFramePtr last_raw;
  double sigma_ref = 0;              // running residual scale of good frames
  int lost_run = 0;
  std::int64_t lidar_offset_ns = 0;
  FixedPatternEstimator fpn;
  std::shared_ptr<LidarPlaneMap> planes;  // of the current keyframe's sweep
  int planes_kf = -1;
  bool have_icp_scan = false;
  std::uint64_t last_icp_scan = 0;     // the sweep last aligned (a sweep serves about three frames)
  std::int64_t last_icp_scan_stamp = 0;
  const LidarScan* last_icp_scan_ptr = nullptr;
  int kf_deferred = 0;
  bool uncertain_prediction = false;  // after a freeze (NUC) or a lost frame: the prediction may be far off
  bool icp_cached = false;            // the last sweep's alignment, for the other frames it serves
  SE3 T_world_icp;
  std::int64_t icp_stamp_ns = 0;
  Mat6 H_icp_cached = Mat6::Zero();
  // All six directions of the last LiDAR constraint, unscaled by lidar_weight (the fallback fuses it with the
  // motion model, in metric units).
  Mat6 H_icp_full = Mat6::Zero(), H_icp_full_cached = Mat6::Zero();
  // The pose of the last tracked frame that had a fresh sweep aligned (the LiDAR-carried velocity's start).
  bool have_fix = false;
  SE3 T_world_fix;
  std::int64_t fix_stamp_ns = 0;
  double fpn_motion_px = 0;          // image motion since the last fixed-pattern update
  bool last_tracked = false;
  // Joint alignment: the local LiDAR map (in the current keyframe's frame) and the current sweep's query points
  // with their ring normals, deskewed to the first frame that used the sweep (later frames move them on).
  tracking_detail::LocalMapWorker local_map;
  tracking_detail::LocalMapWorker::Runner runner;  // where the local map is built (null: in track())
  std::uint64_t frame_no = 0;        // track() calls so far (the local map's swap frame counts them)
  bool have_jq = false;
  std::uint64_t jq_index = 0;
  std::int64_t jq_scan_stamp = 0, jq_t0 = 0;
  const LidarScan* jq_ptr = nullptr;
  std::vector<Eigen::Vector3d> jq_pts, jq_nrm;
  std::vector<int> jq_kind;           // LargePlane::Kind of a floor / ceiling query point, -1 for the others
  CameraPoints jq_sweep;              // the whole sweep, until its floor and ceiling are fitted
  bool jq_planes_done = true;
  // Keyframes whose sweep was deskewed with a known motion (the first one, made before any motion estimate, is
  // skewed by the whole sweep's motion: at 1 m/s 10 cm, which the local map would keep).
  std::set<int> deskewed_kf;

  // A new local map for the current keyframe, current from frame `due` (built on the worker unless
  // joint.map_lag_frames is 0).
  void requestLocalMap(std::uint64_t due) {
    if (!P.joint.enabled || !current_kf) return;
    tracking_detail::LocalMapWorker::Sweeps sweeps;
    for (auto it = keyframes.rbegin(); it != keyframes.rend() && int(sweeps.size()) < P.joint.map_keyframes; ++it)
      if ((*it)->sweep && (!P.deskew || deskewed_kf.count((*it)->id))) sweeps.push_back({(*it)->T_world_cam, (*it)->sweep});
    // Nearest map: the first (skewed) sweep is the map until there is another, as a LiDAR-only odometry has it.
    if (sweeps.empty() && P.joint.nearest_map && current_kf->sweep)
      sweeps.push_back({current_kf->T_world_cam, current_kf->sweep});
    std::reverse(sweeps.begin(), sweeps.end());
    local_map.request(std::move(sweeps), current_kf->T_world_cam, current_kf->id, P.joint.map_lag_frames > 0 ? due : 0,
                      P.joint, P.icp, calib.T_cam_lidar,
                      P.joint.map_lag_frames > 0 ? runner : tracking_detail::LocalMapWorker::Runner());
  }

  // The geometric term of this frame (null without a sweep or a local map). `fresh`: the sweep is new.
  // `planes`: with the sweep's floor and ceiling points (joint.ring_planes).
  std::unique_ptr<GeometricTerm> jointTerm(const ThermalFrame& frame, const LidarScanPtr& scan, bool& fresh,
                                           bool planes) {
    fresh = false;
    if (!P.joint.enabled || !scan || scan->points.empty() || !current_kf) return nullptr;
    const std::shared_ptr<const LocalLidarMap>& map = local_map.current();
    if (!map) return nullptr;
    if (!(have_jq && jq_index == scan->index && jq_scan_stamp == scan->stamp_ns && jq_ptr == scan.get())) {
      have_jq = true;
      jq_index = scan->index;
      jq_scan_stamp = scan->stamp_ns;
      jq_ptr = scan.get();
      jq_t0 = frame.stamp_ns;
      fresh = true;
      DepthSamplingParams whole = P.depth;
      whole.min_depth_m = -1e30;
      const CameraPoints pts = lidarToCamera(*scan, calib.T_cam_lidar, P.deskew ? velocity : Vec6::Zero(),
                                             frame.stamp_ns, lidar_offset_ns, whole);
      if (P.joint.nearest_map)
        sweepQueryPointsNearest(pts, P.joint, P.icp.min_range_m, P.icp.max_range_m, jq_pts, jq_nrm);
      else
        sweepQueryPoints(*scan, pts, P.joint, P.icp.min_range_m, P.icp.max_range_m, jq_pts, jq_nrm);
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
    if (int(jq_pts.size()) < P.joint.min_matched) return nullptr;
    // The sweep deskewed to the first frame that used it, moved on to this frame with the motion model.
    const SE3 D = SE3::exp(velocity * (double(frame.stamp_ns - jq_t0) * 1e-9)).inverse();
    std::vector<Eigen::Vector3d> q, n;
    std::vector<int> kinds;
    q.reserve(jq_pts.size());
    n.reserve(jq_pts.size());
    kinds.reserve(jq_pts.size());
    const Eigen::Matrix3d R = D.rotation();
    for (std::size_t i = 0; i < jq_pts.size(); ++i) {
      if (jq_kind[i] >= 0 && !planes) continue;
      q.push_back(D * jq_pts[i]);
      n.push_back(R * jq_nrm[i]);
      kinds.push_back(jq_kind[i]);
    }
    auto term = std::make_unique<GeometricTerm>(map->matcher(), std::move(q), std::move(n), P.joint, &map->large,
                                                std::move(kinds));
    // The aligner's unknown is T_cur_kf; the map may still be an earlier keyframe's (until its successor is due).
    term->setOffset(current_kf->T_world_cam.inverse() * map->T_world_map);
    return term;
  }

  void applyJoint(AlignmentParams& a, GeometricTerm* geo) const {
    a.geometry = geo;
    a.geometric_weight = P.joint.geometric_weight;
    a.photometric_weight = P.joint.photometric_weight;
    a.degeneracy_ratio = P.joint.degeneracy_ratio;
    a.degeneracy_length_m = P.joint.degeneracy_length_m;
    a.hand_photometric = P.joint.hand_photometric;
    a.geometry_coarsest_level = P.joint.coarsest_level;
  }

  // The geometry alone (the image has no usable texture), with a weak constant-velocity prior for the directions
  // the planes leave open. True when the sweep matched the map well enough and the pose is plausible.
  bool alignGeometryOnly(GeometricTerm& geo, const Keyframe& kf, const TrackingFrame& tf, const SE3& T_pred,
                         const SE3& X_init, std::int64_t stamp_ns, AlignmentResult& out_res) {
    AlignmentParams a = trackParams();
    applyJoint(a, &geo);
    a.photometric_weight = 0;
    a.finest_gnc_nu = 0;
    a.affine = false;
    a.coarsest_level = std::min(a.coarsest_level < 0 ? 1 : a.coarsest_level, 1);
    const double dt = std::max(double(stamp_ns - last_stamp_ns) * 1e-9, 1e-3);
    const double sw = 30.0 * M_PI / 180.0 * dt, sv = 0.5 * dt;
    Mat6 motion = Mat6::Zero();
    for (int k = 0; k < 3; ++k) {
      motion(k, k) = 1.0 / (sw * sw);
      motion(k + 3, k + 3) = 1.0 / (sv * sv);
    }
    const SE3 X_pred = T_pred.inverse() * kf.T_world_cam;
    AlignmentResult r;
    if (P.joint.nearest_map) {
      // A scan-to-local-map ICP: re-associated at every iteration (nearest neighbours move with the pose).
      const GeometrySolve gs = solveGeometry(geo, X_init, X_pred, motion, P.joint.icp_iterations);
      r.ok = gs.ok, r.T_cam_world = gs.X, r.iterations = gs.iterations;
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

  AlignmentParams trackParams() const {
    AlignmentParams a = P.align;
    if (sigma_ref > 0 && a.inlier_threshold <= 0) a.inlier_threshold = 3.0 * sigma_ref;
    return a;
  }

  // A result is only a pose if it is physically plausible: within fail_max_deviation_m of the motion
  // model's prediction, and with a brightness gain near 1 (a NUC shifts the offset; a gain at the solver's
  // clamp means the affine term absorbed a misalignment). Catches a recovery attempt that "converged" tens of
  // metres away on a low-contrast night frame after a freeze.
  bool implausible(const AlignmentResult& r, const Keyframe& kf, const SE3& T_pred) const {
    const SE3 T_world_cam = kf.T_world_cam * r.T_cam_world.inverse();
    if ((T_pred.inverse() * T_world_cam).translation().norm() > P.fail_max_deviation_m) return true;
    const double a = r.affine.empty() ? 1.0 : r.affine[0].a;
    return a < 1.0 / P.fail_max_gain || a > P.fail_max_gain;
  }

  bool failed(const AlignmentResult& r) const {
    if (!r.ok) return true;
    if (r.valid_ratio < P.fail_min_valid_ratio || r.valid < P.fail_min_valid_points) return true;
    if (r.condition > P.fail_max_condition) return true;
    if (sigma_ref > 0 && r.sigma > P.fail_max_sigma_factor * sigma_ref) return true;
    if (sigma_ref > 0 && r.inlier_ratio < P.fail_min_inlier_ratio) return true;
    return false;
  }

  SE3 predict(std::int64_t stamp_ns) const {
    const double dt = double(stamp_ns - last_stamp_ns) * 1e-9;
    return T_world_last * SE3::exp(velocity * dt);
  }

  // `lidar_reference`: the keyframe is taken for its LiDAR sweep (the image has no texture to track); it is
  // made with however few image points there are.
  std::shared_ptr<Keyframe> makeKeyframe(TrackingFrame& tf, const SE3& T_world_cam, const LidarScanPtr& scan,
                                         const Vec6& vel, bool lidar_reference = false) {
    tf.ensureGradients();
    CameraPoints raw_points;
    bool from_lidar = false;
    if (scan && !scan->points.empty()) {
      // The whole sweep (behind the camera too: the map keeps it); selectDepthPoints drops what is not in front.
      DepthSamplingParams whole = P.depth;
      whole.min_depth_m = -1e30;
      raw_points = lidarToCamera(*scan, calib.T_cam_lidar, P.deskew ? vel : Vec6::Zero(), tf.stamp_ns,
                                 lidar_offset_ns, whole);
      from_lidar = true;
    } else {
      // LiDAR outage: carry the depth of the recent keyframes into this frame.
      const SE3 T_cam_world = T_world_cam.inverse();
      const std::size_t n = std::min<std::size_t>(keyframes.size(), std::size_t(std::max(P.window_size, 2)));
      for (std::size_t k = keyframes.size() - n; k < keyframes.size(); ++k) {
        const Keyframe& kf = *keyframes[k];
        const SE3 T = T_cam_world * kf.T_world_cam;
        const Eigen::Matrix3f R = T.rotation().cast<float>();
        const Eigen::Vector3f t = T.translation().cast<float>();
        for (const auto& p : kf.points) raw_points.push_back(R * p + t);
      }
    }
    const PinholeRadTan& cam = calib.camera;
    DepthSamplingStats st;
    CameraPoints pts = selectDepthPoints(raw_points, cam, tf.pyramid.gx[0], tf.pyramid.gy[0], P.depth, &st);
    if (int(pts.size()) < P.kf_min_points && !(lidar_reference && from_lidar)) return nullptr;
    const int coherent = P.lidar_fallback && P.lidar_textureless_ratio > 0 && from_lidar ? int(st.coherent) : -1;
    auto kf = std::make_shared<Keyframe>();
    kf->id = int(keyframes.size());
    kf->frame_index = tf.index;
    kf->stamp_ns = tf.stamp_ns;
    kf->T_world_cam = T_world_cam;
    kf->raw = tf.raw;
    kf->depth_from_lidar = from_lidar;
    kf->lidar_scan_index = scan ? scan->index : 0;
    std::vector<float> z;
    z.reserve(pts.size());
    for (const auto& p : pts) z.push_back(p.z());
    std::nth_element(z.begin(), z.begin() + std::ptrdiff_t(z.size() / 2), z.end());
    kf->median_depth_m = z.empty() ? 0.0 : z[z.size() / 2];
    kf->coherent_points = coherent;
    kf->points = std::move(pts);
    if (from_lidar) kf->sweep = std::make_shared<const CameraPoints>(std::move(raw_points));
    kf->reference = std::make_shared<AlignmentReference>(tf.pyramid, cam, kf->points);
    if (from_lidar && vel.squaredNorm() > 0) deskewed_kf.insert(kf->id);
    if (current_kf) {
      kf->previous_id = current_kf->id;
      kf->T_previous_this = current_kf->T_world_cam.inverse() * T_world_cam;
    }
    return kf;
  }

  // The LiDAR's constraint on this frame's T_cam_kf (X) as a Gaussian (X_icp, H_icp). A sweep not aligned
  // before is aligned point to plane to the keyframe's sweep from the prediction; a sweep already aligned for
  // an earlier frame (a sweep serves about three frames) gives that result moved on by the motion model, with
  // half the information. `stale` says the latter.
  // `for_fallback`: called for the LiDAR fallback alone (tracking.lidar_alignment off).
  bool lidarPrior(const ThermalFrame& frame, const LidarScanPtr& scan, const Keyframe& kf, const SE3& T_pred,
                  SE3& X_icp, Mat6& H_icp, bool& stale, TrackResult& out, bool for_fallback = false) {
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

  // Cells of the depth sampler's grid over the image.
  double gridCells() const {
    const int c = std::max(1, P.depth.grid_cell_px);
    return double((calib.camera.width + c - 1) / c) * double((calib.camera.height + c - 1) / c);
  }

  // T_cam_kf from the LiDAR's constraint (X_icp, H_icp) and the constant-velocity prediction T_pred, whose
  // uncertainty grows with the time since the last pose (at least 0.5 m/s and 30 deg/s): the LiDAR wins in the
  // directions it observes, the prediction in the others.
  SE3 fuseWithMotion(std::int64_t stamp_ns, const SE3& T_pred, const Keyframe& kf, const SE3& X_icp,
                     const Mat6& H_icp, const std::vector<GaussPrior>& extra = {}) const {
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

  void install(const std::shared_ptr<Keyframe>& kf, const Affine& affine_to_prev) {
    // The new keyframe is its own reference: identity affine; older keyframes keep theirs.
    (void)affine_to_prev;
    keyframes.push_back(kf);
    kf_affine[kf->id] = Affine{};
    current_kf = kf;
    // During frame frame_no - 1: the map of the new keyframe is current from the frame map_lag_frames later.
    requestLocalMap(frame_no - 1 + std::uint64_t(std::max(P.joint.map_lag_frames, 1)));
  }
};

Tracker::Tracker(const RigCalibration& calibration, const TrackerParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->calib = calibration;
  impl_->P = params;
  impl_->lidar_offset_ns = std::int64_t(std::llround(calibration.time_offset_s * 1e9));
  impl_->fpn = FixedPatternEstimator(params.fixed_pattern);
}
Tracker::~Tracker() = default;

const std::vector<KeyframePtr>& Tracker::keyframes() const { return impl_->keyframes; }
const TrackerParams& Tracker::params() const { return impl_->P; }
void Tracker::setBackgroundRunner(std::function<void(std::function<void()>)> runner) { impl_->runner = std::move(runner); }

void Tracker::correctKeyframePoses(const std::vector<std::pair<int, SE3>>& id_pose) {
  Impl& d = *impl_;
  d.icp_cached = false;  // its world pose is in the frame before the correction
  for (const auto& [id, pose] : id_pose) {
    if (id < 0 || id >= int(d.keyframes.size())) continue;
    auto kf = std::make_shared<Keyframe>(*d.keyframes[std::size_t(id)]);
    if (d.current_kf && d.current_kf->id == id) {
      // The live pose keeps its offset to the reference keyframe.
      d.T_world_last = pose * (kf->T_world_cam.inverse() * d.T_world_last);
      d.current_kf = kf;
    }
    kf->T_world_cam = pose;
    d.keyframes[std::size_t(id)] = kf;
  }
  // The local map is rebuilt from the corrected keyframe poses, current from the next frame (lag 1) on.
  d.requestLocalMap(d.frame_no + std::uint64_t(std::max(d.P.joint.map_lag_frames, 1)) - 1);
}


TrackResult Tracker::track(const ThermalFramePtr& frame, const LidarScanPtr& scan) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuMs();
  Impl& d = *impl_;
  d.local_map.poll(d.frame_no++);
  TrackResult out;
  out.index = frame->index;
  out.stamp_ns = frame->stamp_ns;
  out.had_lidar = scan != nullptr;
  auto finish = [&]() {
    out.tracking_wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.tracking_ms = threadCpuMs() - cpu0;
    return out;
  };

  // Frozen frame (NUC / shutter): the camera repeats the previous image; it carries no new information.
  if (d.last_raw && meanAbsFrameDifference(*frame, *d.last_raw) <= d.P.frozen_max_mean_diff) {
    out.status = TrackStatus::Frozen;
    d.uncertain_prediction = true;  // the pose is extrapolated through the freeze
    out.T_world_cam = d.have_last ? d.predict(frame->stamp_ns) : SE3();
    out.reference_keyframe = d.current_kf ? d.current_kf->id : -1;
    // The LiDAR keeps running through a NUC freeze: its sweeps carry the pose (in the directions it observes,
    // the motion model in the others), so the first live frame after the freeze starts from a good prediction.
    bool fresh_geo = false;
    std::unique_ptr<GeometricTerm> fgeo;
    // Without the floor and ceiling planes: with them the freezes of the 20 s campus and horseshoe runs came out
    // worse (docs/tracking.md, session 7).
    if (d.have_last && d.current_kf) fgeo = d.jointTerm(*frame, scan, fresh_geo, false);
    AlignmentResult fr;
    if (fgeo && fresh_geo &&
        d.alignGeometryOnly(*fgeo, *d.current_kf, d.work, out.T_world_cam,
                            out.T_world_cam.inverse() * d.current_kf->T_world_cam, frame->stamp_ns, fr)) {
      // The LiDAR keeps running through a NUC freeze: the sweep, matched to the local map, carries the pose
      // (measured better than the fallback below on the 20 s sessions, worse on the 60 s campus: docs/tracking.md).
      const double dt = std::max(double(frame->stamp_ns - d.last_stamp_ns) * 1e-9, 1e-3);
      const SE3 T_world_cam = d.current_kf->T_world_cam * fr.T_cam_world.inverse();
      const Vec6 v = (d.T_world_last.inverse() * T_world_cam).log() / dt;
      d.velocity = d.P.velocity_smoothing * d.velocity + (1.0 - d.P.velocity_smoothing) * v;
      d.T_world_last = T_world_cam;
      d.last_stamp_ns = frame->stamp_ns;
      out.T_world_cam = T_world_cam;
      out.joint = true;
      out.geo_matched = fr.geo_matched;
      out.geo_sigma = fr.geo_sigma;
    } else if (d.have_last && d.current_kf && !fgeo) {
      const Keyframe& fk = *d.current_kf;
      bool stale = false;
      SE3 X_icp;
      Mat6 H_icp;
      if (d.lidarPrior(*frame, scan, fk, out.T_world_cam, X_icp, H_icp, stale, out) && !stale) {
        const double dt = std::max(double(frame->stamp_ns - d.last_stamp_ns) * 1e-9, 1e-3);
        const SE3 T_world_cam = fk.T_world_cam * d.fuseWithMotion(frame->stamp_ns, out.T_world_cam, fk, X_icp, H_icp).inverse();
        const Vec6 v = (d.T_world_last.inverse() * T_world_cam).log() / dt;
        d.velocity = d.P.velocity_smoothing * d.velocity + (1.0 - d.P.velocity_smoothing) * v;
        d.T_world_last = T_world_cam;
        d.last_stamp_ns = frame->stamp_ns;
        out.T_world_cam = T_world_cam;
      }
    }
    return finish();
  }
  d.last_raw = frame;

  // Fixed-pattern estimate: updated while the image moves (from the motion model of tracked frames), so the
  // scene's own detail averages out of it.
  bool update_fpn = false;
  if (d.P.fixed_pattern.enabled && d.have_last && d.last_tracked && d.current_kf) {
    const double dt = std::max(double(frame->stamp_ns - d.last_stamp_ns) * 1e-9, 0.0);
    const double f = 0.5 * (d.calib.camera.fx + d.calib.camera.fy);
    const double depth = std::max(d.current_kf->median_depth_m, 0.5);
    d.fpn_motion_px += f * dt * (d.velocity.head<3>().norm() + d.velocity.tail<3>().norm() / depth);
    if (d.fpn_motion_px >= d.P.fixed_pattern.min_motion_px) {
      update_fpn = true;
      d.fpn_motion_px = 0;
    }
  }
  TrackingFrame& tf = d.work;
  tf.assign(frame, d.P.pyramid_levels, d.P.fixed_pattern.enabled ? &d.fpn : nullptr, update_fpn);

  if (!d.current_kf) {
    const SE3 pose = d.have_last ? d.T_world_last : SE3();
    out.T_world_cam = pose;
    out.status = TrackStatus::Initializing;
    if (scan) {
      if (auto kf = d.makeKeyframe(tf, pose, scan, Vec6::Zero())) {
        d.install(kf, Affine{});
        out.new_keyframe = kf;
        out.status = TrackStatus::Tracked;
        out.reference_keyframe = kf->id;
      }
    }
    d.have_last = true;
    d.T_world_last = pose;
    d.last_stamp_ns = frame->stamp_ns;
    return finish();
  }

  const Keyframe& kf = *d.current_kf;
  const SE3 T_pred = d.predict(frame->stamp_ns);
  bool icp_stale = false;
  SE3 X_icp;
  Mat6 H_icp = Mat6::Zero();
  bool icp_ok = d.lidarPrior(*frame, scan, kf, T_pred, X_icp, H_icp, icp_stale, out);
  std::vector<GaussPrior> priors;
  if (icp_ok) priors.push_back({X_icp, H_icp});
  AlignmentParams ap = d.trackParams();
  setPrior(ap, priors);
  bool joint_fresh = false;
  std::unique_ptr<GeometricTerm> geo =
      d.jointTerm(*frame, scan, joint_fresh, d.P.joint.ring_planes && d.P.joint.ring_planes_textured);
  // The term with the floor and ceiling planes for the frames the LiDAR carries (the same term when the
  // textured frames have them too).
  // Made when first needed (the planes are fitted then, once per sweep).
  std::unique_ptr<GeometricTerm> geo_own;
  auto planesTerm = [&]() -> GeometricTerm* {
    if (!geo || !d.P.joint.ring_planes || d.P.joint.ring_planes_textured || d.P.joint.nearest_map) return geo.get();
    if (!geo_own) {
      bool fresh_again = false;
      geo_own = d.jointTerm(*frame, scan, fresh_again, true);
    }
    return geo_own ? geo_own.get() : geo.get();
  };
  if (geo) d.applyJoint(ap, geo.get());
  AlignmentParams app = ap;  // with the motion prior (not in the recovery attempts: the prediction may be what failed)
  Mat6 motion_info = Mat6::Zero();
  {
    const double dt = std::max(double(frame->stamp_ns - d.last_stamp_ns) * 1e-9, 1e-3);
    const double sw = d.P.motion_prior_sigma_degps * M_PI / 180.0 * dt, sv = d.P.motion_prior_sigma_mps * dt;
    for (int k = 0; k < 3; ++k) {
      motion_info(k, k) = sw > 0 ? 1.0 / (sw * sw) : 0.0;
      motion_info(k + 3, k + 3) = sv > 0 ? 1.0 / (sv * sv) : 0.0;
    }
    if (sw > 0 || sv > 0) {
      std::vector<GaussPrior> with_motion = priors;
      with_motion.push_back({T_pred.inverse() * kf.T_world_cam, motion_info});
      setPrior(app, with_motion);
    }
  }
  Affine aff0 = d.kf_affine[kf.id];
  // Start from the prediction, not the ICP pose (its weak directions are not trusted), unless the prediction
  // itself is in doubt and the LiDAR re-found the pose.
  const SE3 X_init = (icp_ok && d.uncertain_prediction) ? X_icp : T_pred.inverse() * kf.T_world_cam;
  // A textureless keyframe with the LiDAR at hand: the image alignment would only follow the fixed pattern.
  // Between sweeps (no LiDAR constraint for this frame) the motion model, anchored by the last sweep, carries it.
  const bool textureless = d.P.lidar_fallback && d.P.lidar_textureless_ratio > 0 && kf.coherent_points >= 0 &&
                           kf.coherent_points < d.P.lidar_textureless_ratio * double(kf.points.size()) &&
                           double(kf.points.size()) - kf.coherent_points > d.P.lidar_pattern_cells * d.gridCells();
  AlignmentResult res;
  if (!textureless) res = d.aligner.align(*kf.reference, tf.pyramid, X_init, aff0, app, true);
  auto failedHere = [&](const AlignmentResult& r) { return d.failed(r) || d.implausible(r, kf, T_pred); };
  bool fail = textureless || failedHere(res);
  const bool prior_held = !fail;  // the attempt with the prior succeeded: keep the prior in the refinement
  if (fail && !textureless) {
    // Recovery 1: no motion since the last frame (the constant-velocity guess may be what failed).
    AlignmentResult r2 =
        d.aligner.align(*kf.reference, tf.pyramid, d.T_world_last.inverse() * kf.T_world_cam, aff0, ap, true);
    if (!failedHere(r2) || (r2.ok && (!res.ok || r2.sigma < res.sigma))) res = r2;
    fail = failedHere(res);
  }
  if (fail && !textureless) {
    // Recovery 2: a small grid of rotations about the predicted pose (a turn during a NUC freeze or a jerk
    // leaves the constant-velocity guess tens of degrees off); the best non-failing candidate wins.
    const double step = d.P.recovery_grid_step_deg * M_PI / 180.0;
    for (int axis : {1, 0}) {
      for (int k = -d.P.recovery_grid_steps; k <= d.P.recovery_grid_steps && fail; ++k) {
        if (k == 0) continue;
        Vec3 w = Vec3::Zero();
        w[axis] = k * step;
        const SE3 T_try = T_pred * SE3(SO3::exp(w), Vec3::Zero());
        AlignmentResult r3 = d.aligner.align(*kf.reference, tf.pyramid, T_try.inverse() * kf.T_world_cam, aff0, ap, true);
        if (!failedHere(r3)) {
          res = r3;
          fail = false;
        }
      }
      if (!fail) break;
    }
  }
  out.reference_keyframe = kf.id;
  SE3 T_world_cam = T_pred;
  // Joint alignment: the image gave nothing usable (or has no texture); the sweep against the local map alone.
  bool geo_only = false;
  // With the nearest-neighbour map a textureless keyframe's frames are this scan-to-local-map ICP (session 8).
  if (fail && geo && (!textureless || d.P.joint.textureless || d.P.joint.nearest_map)) {
    AlignmentResult rg;
    const SE3 X_start = (d.uncertain_prediction || textureless) ? T_pred.inverse() * kf.T_world_cam : X_init;
    if (d.alignGeometryOnly(textureless ? *planesTerm() : *geo, kf, tf, T_pred, X_start, frame->stamp_ns, rg)) {
      geo_only = true;
      res = std::move(rg);
    }
  }
  // Without the LiDAR prior, the sweep is aligned only now, for the fallback.
  if (geo_only) {
    T_world_cam = kf.T_world_cam * res.T_cam_world.inverse();
    out.status = TrackStatus::Tracked;
    out.lidar_only = true;
    d.lost_run = 0;
    res.affine.assign(1, d.kf_affine[kf.id]);
  } else if (fail && d.P.lidar_fallback && !d.P.lidar_alignment)
    icp_ok = d.lidarPrior(*frame, scan, kf, T_pred, X_icp, H_icp, icp_stale, out, true);
  if (geo_only) {
  } else if (fail && d.P.lidar_fallback && (icp_ok || textureless)) {
    // The image gave nothing usable: the LiDAR alignment holds the directions it observes, the motion model
    // the others (as through a NUC freeze), and the frame counts as tracked.
    // The sweep's height, pitch and roll are not trusted (its floor and ceiling are only rings: 5-16 cm and up to
    // 1 deg off in the corridor, against a few millimetres and 0.2 deg horizontally), nor is the motion model's
    // extrapolation of them, which runs away without a measurement: they are held at the last frame's.
    const Mat6 hold = nonHorizontalHold(d.calib.T_cam_lidar, 0.005, 0.1 * M_PI / 180.0);
    const SE3 X_last = d.T_world_last.inverse() * kf.T_world_cam;
    // With the floor and ceiling planes (joint.ring_planes) those directions are observed instead: the sweep
    // against the local map, its floor and ceiling points matched to the map's, gives them (the horizontal
    // pose still comes from the keyframe sweep's alignment and the motion model, which measured better).
    std::vector<GaussPrior> vertical = {GaussPrior{X_last, hold}};
    out.held = true;
    GeometricTerm* geo_planes = d.P.joint.ring_planes ? planesTerm() : nullptr;
    if (geo_planes) {
      AlignmentResult rp;
      if (d.alignGeometryOnly(*geo_planes, kf, tf, T_pred, T_pred.inverse() * kf.T_world_cam, frame->stamp_ns, rp) &&
          geo_planes->planeMatched() >= d.P.joint.min_matched) {
        // A measurement of them, weighed against the last frame's: each sweep's solve has centimetre noise
        // there, which the hold (5 mm / 0.1 deg) smooths over a few frames (measured: docs/tracking.md, session 7).
        vertical.push_back({rp.T_cam_world, nonHorizontalHold(d.calib.T_cam_lidar, d.P.joint.plane_sigma_m,
                                                              d.P.joint.plane_sigma_deg * M_PI / 180.0)});
        out.held = false;
      }
    }
    const Mat6 H_h = d.P.lidar_horizontal_only ? horizontalMarginal(d.H_icp_full, d.calib.T_cam_lidar) : d.H_icp_full;
    T_world_cam = kf.T_world_cam * d.fuseWithMotion(frame->stamp_ns, T_pred, kf, icp_ok ? X_icp : X_last,
                                                    icp_ok ? H_h : Mat6(Mat6::Zero()), vertical)
                                       .inverse();
    out.status = TrackStatus::Tracked;
    out.lidar_only = true;
    d.lost_run = 0;
    res.affine.assign(1, d.kf_affine[kf.id]);
  } else if (!fail) {
    T_world_cam = kf.T_world_cam * res.T_cam_world.inverse();
    d.kf_affine[kf.id] = res.affine[0];
    out.status = TrackStatus::Tracked;
    d.sigma_ref = d.sigma_ref > 0 ? 0.95 * d.sigma_ref + 0.05 * res.sigma : res.sigma;
    d.lost_run = 0;

    // Window refinement of the current pose against the recent keyframes.
    if (d.P.window_size > 1 && d.keyframes.size() >= 2) {
      const std::size_t n = std::min<std::size_t>(d.keyframes.size(), std::size_t(d.P.window_size));
      std::vector<const AlignmentReference*> refs;
      std::vector<SE3> poses;
      std::vector<Affine> affs;
      for (std::size_t k = d.keyframes.size() - n; k < d.keyframes.size(); ++k) {
        const Keyframe& w = *d.keyframes[k];
        refs.push_back(w.reference.get());
        poses.push_back(w.T_world_cam);
        auto it = d.kf_affine.find(w.id);
        affs.push_back(it != d.kf_affine.end() ? it->second : res.affine[0]);
      }
      // The same priors for the unknown T_cam_world (same left perturbation as T_cam_kf).
      std::vector<GaussPrior> rpri;
      if (icp_ok) rpri.push_back({X_icp * kf.T_world_cam.inverse(), H_icp});
      if (prior_held && motion_info.diagonal().sum() > 0) rpri.push_back({T_pred.inverse(), motion_info});
      AlignmentParams rp = ap;
      setPrior(rp, rpri);
      if (geo) geo->setOffset(d.local_map.current()->T_world_map);  // the window's unknown is T_cam_world
      rp.coarsest_level = d.P.refine_coarsest_level;
      rp.max_iterations = d.P.refine_iterations;
      rp.finest_gnc_nu = 0;  // starts from the converged frame pose: no coarse-level bias to undo
      AlignmentResult rr = d.aligner.alignWindow(refs, poses, tf.pyramid, T_world_cam.inverse(), affs, rp, false);
      if (rr.ok && rr.valid_ratio >= d.P.fail_min_valid_ratio) {
        const SE3 T_ref = rr.T_cam_world.inverse();
        const SE3 delta = T_world_cam.inverse() * T_ref;
        if (delta.translation().norm() < d.P.refine_max_correction_m &&
            rotationDeg(delta) < d.P.refine_max_correction_deg) {
          T_world_cam = T_ref;
          out.refined = true;
          std::size_t j = 0;
          for (std::size_t k = d.keyframes.size() - n; k < d.keyframes.size(); ++k, ++j)
            d.kf_affine[d.keyframes[k]->id] = rr.affine[j];
        }
      }
    }
  } else {
    out.status = TrackStatus::Lost;
    ++d.lost_run;
  }
  out.T_world_cam = T_world_cam;
  out.affine = res.affine.empty() ? Affine{} : res.affine[0];
  out.sigma = res.sigma;
  out.rms = res.rms;
  out.inlier_ratio = res.inlier_ratio;
  out.valid_ratio = res.valid_ratio;
  out.condition = res.condition;
  out.points = res.points;
  out.valid = res.valid;
  out.iterations = res.iterations;
  out.tracked_pixels = std::move(res.tracked_pixels);
  if (geo) {
    out.joint = true;
    out.geo_matched = res.geo_matched;
    out.geo_sigma = res.geo_sigma;
    out.photo_handed = res.photo_handed;
    out.geo_handed = res.geo_handed;
    out.photo_degenerate = res.photo_degenerate;
    out.geo_degenerate = res.geo_degenerate;
    out.photo_weakest = res.photo_weakest;
    out.geo_weakest = res.geo_weakest;
  }

  // Motion model: only from tracked frames, so a lost frame does not corrupt the velocity.
  const double dt = double(frame->stamp_ns - d.last_stamp_ns) * 1e-9;
  const bool fresh_sweep = (icp_ok && !icp_stale) || (geo && joint_fresh);
  const bool sweep_stale = geo ? !joint_fresh : icp_stale;
  if (out.lidar_only) {
    // LiDAR-carried frames: the velocity from one fresh sweep's pose to the next (about 0.1 s apart). From
    // frame to frame, a sweep correcting the extrapolation would read as a spike of hundreds of deg/s, and
    // the next prediction would overshoot by as much as was corrected.
    if (fresh_sweep && d.have_fix) {
      const double dts = double(frame->stamp_ns - d.fix_stamp_ns) * 1e-9;
      if (dts > 0.02 && dts < 0.5) {
        const Vec6 v = (d.T_world_fix.inverse() * T_world_cam).log() / dts;
        d.velocity = 0.5 * d.velocity + 0.5 * v;
      }
    }
  } else if (out.status == TrackStatus::Tracked && dt > 1e-6) {
    // Smoothed: one noisy frame (or a short degenerate stretch) must not throw the prediction, which
    // also carries the pose through frozen (NUC) frames.
    const Vec6 v = (d.T_world_last.inverse() * T_world_cam).log() / dt;
    d.velocity = d.P.velocity_smoothing * d.velocity + (1.0 - d.P.velocity_smoothing) * v;
  }
  if (fresh_sweep && out.status == TrackStatus::Tracked) {
    d.have_fix = true;
    d.T_world_fix = T_world_cam;
    d.fix_stamp_ns = frame->stamp_ns;
  }

  // Keyframe decision.
  bool want_kf = false;
  if (out.lidar_only) {
    // The image alignment failed: a new keyframe only where its sweep is fresh and the LiDAR's reference has
    // moved on by the usual translation or rotation (a keyframe per sweep would chain each alignment's
    // error). Each new keyframe is tested for texture again, so the image takes over where it can.
    const SE3 rel = kf.T_world_cam.inverse() * T_world_cam;
    const double trans = rel.translation().norm();
    want_kf = !sweep_stale && scan && (trans > d.P.kf_max_translation_rel * std::max(kf.median_depth_m, 0.5) ||
                                     rotationDeg(rel) > d.P.kf_max_rotation_deg || trans > d.P.kf_max_translation_m);
  } else if (out.status == TrackStatus::Tracked) {
    const SE3 rel = kf.T_world_cam.inverse() * T_world_cam;
    const double trans = rel.translation().norm();
    want_kf = res.valid_ratio < d.P.kf_min_visible_ratio || trans > d.P.kf_max_translation_m ||
              trans > d.P.kf_max_translation_rel * std::max(kf.median_depth_m, 0.5) ||
              rotationDeg(rel) > d.P.kf_max_rotation_deg ||
              (!kf.depth_from_lidar && scan != nullptr);  // LiDAR is back: take fresh depth at once
  } else if (out.status == TrackStatus::Lost && d.lost_run >= d.P.reinit_after_lost && scan) {
    want_kf = true;  // restart from the predicted pose with fresh depth; the trajectory stays continuous
  }
  // A new sweep arrives within two frames: take the keyframe there, with the LiDAR alignment behind its pose
  // (unless the keyframe's view is already mostly lost).
  if (want_kf && out.status == TrackStatus::Tracked && icp_stale && d.kf_deferred < 2 &&
      res.valid_ratio >= 0.5 * d.P.kf_min_visible_ratio) {
    want_kf = false;
    ++d.kf_deferred;
  }
  if (want_kf) {
    d.kf_deferred = 0;
    if (auto nk = d.makeKeyframe(tf, T_world_cam, scan, d.velocity, out.lidar_only)) {
      if (out.status == TrackStatus::Tracked && !out.lidar_only) nk->information = res.information;
      if (out.status == TrackStatus::Lost) {
        out.status = TrackStatus::Reinitialized;
        d.lost_run = 0;
      }
      d.install(nk, out.affine);
      out.new_keyframe = nk;
    }
  }

  d.T_world_last = T_world_cam;
  d.last_stamp_ns = frame->stamp_ns;
  d.have_last = true;
  d.last_tracked = out.status == TrackStatus::Tracked;
  d.uncertain_prediction = !d.last_tracked;
  return finish();
}

}  // namespace thermomap
