#include "thermomap/tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <time.h>

namespace thermomap {

const char* toString(TrackStatus s) {
  switch (s) {
    case TrackStatus::Initializing: return "initializing";
    case TrackStatus::Tracked: return "tracked";
    case TrackStatus::Frozen: return "frozen";
    case TrackStatus::Lost: return "lost";
    case TrackStatus::Reinitialized: return "reinitialized";
  }
  return "?";
}

namespace {
constexpr double kRadToDeg = 57.29577951308232;

double rotationDeg(const SE3& T) { return T.so3().log().norm() * kRadToDeg; }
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

  AlignmentParams trackParams() const {
    AlignmentParams a = P.align;
    if (sigma_ref > 0 && a.inlier_threshold <= 0) a.inlier_threshold = 3.0 * sigma_ref;
    return a;
  }

  bool failed(const AlignmentResult& r) const {
    if (!r.ok) return true;
    if (r.valid_ratio < P.fail_min_valid_ratio) return true;
    if (r.condition > P.fail_max_condition) return true;
    if (sigma_ref > 0 && r.sigma > P.fail_max_sigma_factor * sigma_ref) return true;
    if (sigma_ref > 0 && r.inlier_ratio < P.fail_min_inlier_ratio) return true;
    return false;
  }

  SE3 predict(std::int64_t stamp_ns) const {
    const double dt = double(stamp_ns - last_stamp_ns) * 1e-9;
    return T_world_last * SE3::exp(velocity * dt);
  }

  std::shared_ptr<Keyframe> makeKeyframe(TrackingFrame& tf, const SE3& T_world_cam, const LidarScanPtr& scan,
                                         const Vec6& vel) {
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
    if (int(pts.size()) < P.kf_min_points) return nullptr;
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
    kf->median_depth_m = z[z.size() / 2];
    kf->points = std::move(pts);
    if (from_lidar) kf->sweep = std::make_shared<const CameraPoints>(std::move(raw_points));
    kf->reference = std::make_shared<AlignmentReference>(tf.pyramid, cam, kf->points);
    if (current_kf) {
      kf->previous_id = current_kf->id;
      kf->T_previous_this = current_kf->T_world_cam.inverse() * T_world_cam;
    }
    return kf;
  }

  void install(const std::shared_ptr<Keyframe>& kf, const Affine& affine_to_prev) {
    // The new keyframe is its own reference: identity affine; older keyframes keep theirs.
    (void)affine_to_prev;
    keyframes.push_back(kf);
    kf_affine[kf->id] = Affine{};
    current_kf = kf;
  }
};

Tracker::Tracker(const RigCalibration& calibration, const TrackerParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->calib = calibration;
  impl_->P = params;
  impl_->lidar_offset_ns = std::int64_t(std::llround(calibration.time_offset_s * 1e9));
}
Tracker::~Tracker() = default;

const std::vector<KeyframePtr>& Tracker::keyframes() const { return impl_->keyframes; }
const TrackerParams& Tracker::params() const { return impl_->P; }

void Tracker::correctKeyframePoses(const std::vector<std::pair<int, SE3>>& id_pose) {
  Impl& d = *impl_;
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
}

namespace {
// CPU time of the calling thread: what one frame costs on one core, whatever else shares the machine.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
}  // namespace

TrackResult Tracker::track(const ThermalFramePtr& frame, const LidarScanPtr& scan) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuMs();
  Impl& d = *impl_;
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
    out.T_world_cam = d.have_last ? d.predict(frame->stamp_ns) : SE3();
    out.reference_keyframe = d.current_kf ? d.current_kf->id : -1;
    return finish();
  }
  d.last_raw = frame;

  TrackingFrame& tf = d.work;
  tf.assign(frame, d.P.pyramid_levels);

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
  const AlignmentParams ap = d.trackParams();
  AlignmentParams app = ap;  // with the motion prior (not in the recovery attempts: the prediction may be what failed)
  {
    const double dt = std::max(double(frame->stamp_ns - d.last_stamp_ns) * 1e-9, 1e-3);
    const double sw = d.P.motion_prior_sigma_degps * M_PI / 180.0 * dt, sv = d.P.motion_prior_sigma_mps * dt;
    app.use_prior = sw > 0 || sv > 0;
    app.prior_center = T_pred.inverse() * kf.T_world_cam;
    for (int k = 0; k < 3; ++k) {
      app.prior_information(k) = sw > 0 ? 1.0 / (sw * sw) : 0.0;
      app.prior_information(k + 3) = sv > 0 ? 1.0 / (sv * sv) : 0.0;
    }
  }
  Affine aff0 = d.kf_affine[kf.id];
  AlignmentResult res = d.aligner.align(*kf.reference, tf.pyramid, T_pred.inverse() * kf.T_world_cam, aff0, app, true);
  bool fail = d.failed(res);
  const bool prior_held = !fail;  // the attempt with the prior succeeded: keep the prior in the refinement
  if (fail) {
    // Recovery 1: no motion since the last frame (the constant-velocity guess may be what failed).
    AlignmentResult r2 =
        d.aligner.align(*kf.reference, tf.pyramid, d.T_world_last.inverse() * kf.T_world_cam, aff0, ap, true);
    if (!d.failed(r2) || (r2.ok && (!res.ok || r2.sigma < res.sigma))) res = r2;
    fail = d.failed(res);
  }
  if (fail) {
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
        if (!d.failed(r3)) {
          res = r3;
          fail = false;
        }
      }
      if (!fail) break;
    }
  }
  out.reference_keyframe = kf.id;
  SE3 T_world_cam = T_pred;
  if (!fail) {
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
      AlignmentParams rp = prior_held ? app : ap;
      rp.prior_center = T_pred.inverse();
      rp.coarsest_level = d.P.refine_coarsest_level;
      rp.max_iterations = d.P.refine_iterations;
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

  // Motion model: only from tracked frames, so a lost frame does not corrupt the velocity.
  const double dt = double(frame->stamp_ns - d.last_stamp_ns) * 1e-9;
  if (out.status == TrackStatus::Tracked && dt > 1e-6) {
    // Smoothed: one noisy frame (or a short degenerate stretch) must not throw the prediction, which
    // also carries the pose through frozen (NUC) frames.
    const Vec6 v = (d.T_world_last.inverse() * T_world_cam).log() / dt;
    d.velocity = d.P.velocity_smoothing * d.velocity + (1.0 - d.P.velocity_smoothing) * v;
  }

  // Keyframe decision.
  bool want_kf = false;
  if (out.status == TrackStatus::Tracked) {
    const SE3 rel = kf.T_world_cam.inverse() * T_world_cam;
    const double trans = rel.translation().norm();
    want_kf = res.valid_ratio < d.P.kf_min_visible_ratio || trans > d.P.kf_max_translation_m ||
              trans > d.P.kf_max_translation_rel * std::max(kf.median_depth_m, 0.5) ||
              rotationDeg(rel) > d.P.kf_max_rotation_deg ||
              (!kf.depth_from_lidar && scan != nullptr);  // LiDAR is back: take fresh depth at once
  } else if (out.status == TrackStatus::Lost && d.lost_run >= d.P.reinit_after_lost && scan) {
    want_kf = true;  // restart from the predicted pose with fresh depth; the trajectory stays continuous
  }
  if (want_kf) {
    if (auto nk = d.makeKeyframe(tf, T_world_cam, scan, d.velocity)) {
      if (out.status == TrackStatus::Tracked) nk->information = res.information;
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
  return finish();
}

}  // namespace thermomap
