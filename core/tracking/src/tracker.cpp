// Tracker::track(): frozen frames, the image alignment and its recovery, the LiDAR fallback, the motion model and
// the keyframe decision (the LiDAR constraints are in tracker_lidar.cpp, keyframe creation in tracker_keyframes.cpp).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "tracker_impl.h"

namespace thermomap {

using tracking_detail::GaussPrior;
using tracking_detail::horizontalMarginal;
using tracking_detail::nonHorizontalHold;
using tracking_detail::rotationDeg;
using tracking_detail::setPrior;
using tracking_detail::threadCpuMs;

Tracker::Tracker(const RigCalibration& calibration, const TrackerParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->calib = calibration;
  impl_->P = params;
  impl_->image_lag_s = imageLagUsedS(calibration, params);
  // The LiDAR time of what an image shows: its stamp, less the lag, plus the clock offset.
  impl_->lidar_offset_ns = std::int64_t(std::llround((calibration.time_offset_s - impl_->image_lag_s) * 1e9));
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
  d.local_map.poll(d.frame_no++, d.P.joint.map_max_late_frames);
  TrackResult out;
  out.index = frame->index;
  out.stamp_ns = frame->stamp_ns;
  out.had_lidar = scan != nullptr;
  auto finish = [&]() {
    out.T_world_cam_at_stamp =
        d.image_lag_s > 0 ? out.T_world_cam * SE3::exp(d.velocity * d.image_lag_s) : out.T_world_cam;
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
    // worse (docs/tracking-joint.md, session 7).
    if (d.have_last && d.current_kf && d.P.joint.enabled) fgeo = d.jointTerm(*frame, scan, fresh_geo, false);
    AlignmentResult fr;
    if (fgeo && fresh_geo &&
        d.alignGeometryOnly(*fgeo, *d.current_kf, d.work, out.T_world_cam,
                            out.T_world_cam.inverse() * d.current_kf->T_world_cam, frame->stamp_ns, fr, false)) {
      // The LiDAR keeps running through a NUC freeze: the sweep, matched to the local map, carries the pose
      // (measured better than the fallback below on the 20 s sessions, worse on the 60 s campus: docs/tracking-joint.md, session 5).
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
  std::unique_ptr<GeometricTerm> geo = !d.P.joint.enabled ? nullptr :
      d.jointTerm(*frame, scan, joint_fresh, d.P.joint.ring_planes && d.P.joint.ring_planes_textured, false, true);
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
  if (geo) {
    // The sweep's move from its middle to this frame by the motion model, whose angular rate is as uncertain as
    // it has lately been changing, up to JointParams::transport_sigma_degps.
    const std::int64_t mid_ns = (scan->stamp_ns + scan->end_stamp_ns) / 2 - d.lidar_offset_ns;
    const double rate_sigma = std::min(d.P.joint.transport_sigma_degps * M_PI / 180.0, d.rate_innovation_radps);
    // Not where the sweep is on the interpolated pose at its own middle (JointParams::sweep_interpolation).
    if (geo->interpolationS() <= 0) geo->setTransport(double(frame->stamp_ns - mid_ns) * 1e-9, rate_sigma);
    d.applyJoint(ap, geo.get());
    // T_cam_kf a time tau later is exp(-tau v) T_cam_kf (v: T_world_cam's twist per second).
    ap.motion_twist = -d.velocity;
  }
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
  // Where the sweep is blind in a direction (a tunnel's axis), a lower ratio (lidar_textureless_blind_ratio).
  const double textureless_ratio =
      texturelessRatio(d.P.lidar_textureless_ratio, d.P.lidar_textureless_blind_ratio, d.sweep_blind);
  const bool textureless = d.P.lidar_fallback && textureless_ratio > 0 && kf.coherent_points >= 0 &&
                           kf.coherent_points < textureless_ratio * double(kf.points.size()) &&
                           double(kf.points.size()) - kf.coherent_points > d.P.lidar_pattern_cells * d.gridCells();
  // The scan-to-local-map fallback's term (without the joint alignment; with it, `geo` is that term): the sweep
  // against the local map, for the LiDAR's check of the image and for the frames the LiDAR carries.
  bool fb_fresh = false;
  std::unique_ptr<GeometricTerm> fb_own;
  if (!geo && d.P.lidar_fallback && d.P.lidar_scan_to_map) fb_own = d.jointTerm(*frame, scan, fb_fresh, false);
  GeometricTerm* fb = geo ? geo.get() : fb_own.get();
  if (geo) fb_fresh = joint_fresh;
  const bool distrusted = d.P.lidar_scan_to_map && kf.id == d.distrusted_kf;
  AlignmentResult res;
  // A distrusted keyframe's frames are still aligned by the image: its pose is used when the LiDAR cannot carry
  // the frame (an open campus square: the frames were lost otherwise, docs/tracking-lidar.md, session 10).
  if (!textureless) res = d.aligner.align(*kf.reference, tf.pyramid, X_init, aff0, app, true);
  auto failedHere = [&](const AlignmentResult& r) { return d.failed(r) || d.implausible(r, kf, T_pred); };
  bool fail = textureless || distrusted || failedHere(res);
  std::unique_ptr<AlignmentResult> image_spare;  // a distrusted image's own pose, in case the LiDAR fails
  if (distrusted && !failedHere(res)) image_spare = std::make_unique<AlignmentResult>(res);
  const bool prior_held = !fail;  // the attempt with the prior succeeded: keep the prior in the refinement
  if (fail && !textureless && !distrusted) {
    // Recovery 1: no motion since the last frame (the constant-velocity guess may be what failed).
    AlignmentResult r2 =
        d.aligner.align(*kf.reference, tf.pyramid, d.T_world_last.inverse() * kf.T_world_cam, aff0, ap, true);
    if (!failedHere(r2) || (r2.ok && (!res.ok || r2.sigma < res.sigma))) res = r2;
    fail = failedHere(res);
  }
  if (fail && !textureless && !distrusted) {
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
  // A blacked-out image (steam, smoke): the alignment still converges, confidently, on what contrast is left, and
  // stalls. Its information falls far below the session's recent level: the frame and the rest of its keyframe's
  // are carried by the LiDAR (the keyframe is distrusted), and the image is tried again at the next keyframe.
  // Only with a sweep at hand and the keyframe's depth from the LiDAR: in a LiDAR outage the depth is carried over
  // from older keyframes, the information falls with it, and the LiDAR could not take the frame anyway (the 2 s
  // outage of test_engine_sim_session lost 26 frames).
  //
  // With the joint alignment the sweep is in the same solve: where it observes every direction (the campus's open
  // squares, a tunnel with its end in view), a weak image cannot pull the pose far, and the joint pose is better
  // than the sweep's alone (20 s campus: 94 frames handed to the LiDAR, 0.33 % against 0.05 %). The image is only
  // distrusted where the sweep leaves a direction to it (below lidar_degeneracy_ratio: a tunnel's axis in steam).
  if (!fail && d.P.lidar_fallback && d.P.lidar_scan_to_map && d.P.blackout_info_ratio > 0 && scan &&
      kf.depth_from_lidar) {
    const double info = res.information.block<3, 3>(0, 0).trace();
    const bool sweep_sees_all =
        geo && res.geo_matched > 0 &&
        !sweepLeavesADirection(res.geo_information, geo->leverArmM(), d.P.lidar_degeneracy_ratio);
    // The reference is only trusted after some clear frames: from a single one (at the start of tunnel-long, at
    // 13 m/s from rest) the second frame's information fell below 0.3 of it and the first keyframe went to the
    // LiDAR, which cannot see the tunnel's axis, before the image had given the speed (docs/tracking-lidar.md, session 10).
    constexpr int kBlackoutWarmupFrames = 15;
    const bool low = d.image_info_frames >= kBlackoutWarmupFrames && info < d.P.blackout_info_ratio * d.image_info_ref;
    // With the joint alignment, optionally (blackout_min_frames), a blackout is a lasting drop: a dip of a frame or
    // two keeps the joint pose (the horseshoe tunnel, 60 s seed 3: one frame's dip handed its keyframe to the LiDAR;
    // off by default: tunnel-long's steam-like stretches go in and out of the ratio, docs/tracking-lidar.md, session 12).
    d.low_info_run = low ? d.low_info_run + 1 : 0;
    const int min_run = d.P.joint.enabled ? std::max(d.P.blackout_min_frames, 1) : 1;
    if (low && d.low_info_run < min_run && !sweep_sees_all) {
      // not yet a blackout: the joint pose is kept and the reference is not updated
    } else if (low && !sweep_sees_all) {
      image_spare = std::make_unique<AlignmentResult>(res);
      fail = true;
      d.distrusted_kf = kf.id;
      d.carried_kf.insert(kf.id);
      out.image_distrusted = true;
    } else if (info > 0) {
      // The reference follows the clear frames (log average: the plain mean over the first 50, then a weight of
      // 0.02); a lasting drop to below half is let in slowly.
      ++d.image_info_frames;
      const double a = std::max(0.02, 1.0 / d.image_info_frames);
      if (d.image_info_ref <= 0) d.image_info_ref = info;
      else if (info >= 0.5 * d.image_info_ref || d.image_info_frames <= kBlackoutWarmupFrames)
        d.image_info_ref = std::exp((1 - a) * std::log(d.image_info_ref) + a * std::log(info));
      else d.image_info_ref *= 0.998;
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
    // With lidar_scan_to_map the sweep's surface points (lidar_surface_points), as the fallback without the joint
    // alignment has them; the image-tracked frames keep the whole sweep.
    bool fresh_surface = false;
    std::unique_ptr<GeometricTerm> geo_surface =
        d.P.lidar_scan_to_map ? d.jointTerm(*frame, scan, fresh_surface, false, true) : nullptr;
    if (d.alignGeometryOnly(geo_surface ? *geo_surface : textureless ? *planesTerm() : *geo, kf, tf, T_pred, X_start,
                            frame->stamp_ns, rg)) {
      geo_only = true;
      if (joint_fresh) d.carried_degenerate = d.sweep_blind = d.geo_only_degenerate > 0;
      res = std::move(rg);
    }
  }
  // Without the joint alignment: the scan-to-local-map ICP, 6-DOF (lidar_scan_to_map).
  if (fail && !geo_only && !geo && fb && d.P.lidar_fallback) {
    AlignmentResult rg;
    if (d.alignGeometryOnly(*fb, kf, tf, T_pred, T_pred.inverse() * kf.T_world_cam, frame->stamp_ns, rg)) {
      geo_only = true;
      res = std::move(rg);
    }
  }
  if (fail && !geo_only && image_spare) {
    res = std::move(*image_spare);
    fail = false;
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
        // there, which the hold (5 mm / 0.1 deg) smooths over a few frames (measured: docs/tracking-joint.md, session 7).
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
  if (out.lidar_only && d.local_map.current()) out.carried_map = d.local_map.current()->carried;
  if (geo && joint_fresh && !geo_only && !out.lidar_only && out.status == TrackStatus::Tracked && res.geo_matched > 0)
    d.sweep_blind = sweepLeavesADirection(res.geo_information, geo->leverArmM(), d.P.lidar_degeneracy_ratio);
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
    if (res.shift_info_image > 0 && res.shift_info_sweep > 0) {
      out.lag_error_s = res.shift_sweep_s - res.shift_image_s;
      out.lag_error_info = 1.0 / (1.0 / res.shift_info_image + 1.0 / res.shift_info_sweep);
    }
  }

  // Motion model: only from tracked frames, so a lost frame does not corrupt the velocity.
  const double dt = double(frame->stamp_ns - d.last_stamp_ns) * 1e-9;
  const bool fresh_sweep = (icp_ok && !icp_stale) || (geo && joint_fresh) || (out.lidar_only && fb_own && fb_fresh);
  const bool sweep_stale = geo ? !joint_fresh : (out.lidar_only && fb_own && !icp_ok) ? !fb_fresh : icp_stale;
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
    const double innovation = (v.head<3>() - d.velocity.head<3>()).squaredNorm();
    d.rate_innovation_radps = std::sqrt(0.5 * d.rate_innovation_radps * d.rate_innovation_radps + 0.5 * innovation);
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

  d.noteCarriedSweep(out.lidar_only && fb_fresh && (fb_own || (geo && geo_only)),
                     out.status == TrackStatus::Tracked && !out.lidar_only, T_world_cam);
  d.T_world_last = T_world_cam;
  d.last_stamp_ns = frame->stamp_ns;
  d.have_last = true;
  d.last_tracked = out.status == TrackStatus::Tracked;
  d.uncertain_prediction = !d.last_tracked;
  return finish();
}

}  // namespace thermomap
