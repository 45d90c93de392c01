// Tracker's keyframes: made from a frame and its sweep (or propagated depth), and installed as the reference.
#include <algorithm>
#include <cmath>

#include "tracker_impl.h"

namespace thermomap {

using tracking_detail::GaussPrior;
using tracking_detail::horizontalMarginal;
using tracking_detail::rotationDeg;
using tracking_detail::setPrior;

// `lidar_reference`: the keyframe is taken for its LiDAR sweep (the image has no texture to track); it is
// made with however few image points there are.
std::shared_ptr<Keyframe> Tracker::Impl::makeKeyframe(TrackingFrame& tf, const SE3& T_world_cam, const LidarScanPtr& scan,
                                                      const Vec6& vel, bool lidar_reference) {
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
  if (lidar_reference) carried_kf.insert(kf->id);
  if (current_kf) {
    kf->previous_id = current_kf->id;
    kf->T_previous_this = current_kf->T_world_cam.inverse() * T_world_cam;
  }
  return kf;
}

void Tracker::Impl::install(const std::shared_ptr<Keyframe>& kf, const Affine& affine_to_prev) {
  // The new keyframe is its own reference: identity affine; older keyframes keep theirs.
  (void)affine_to_prev;
  keyframes.push_back(kf);
  kf_affine[kf->id] = Affine{};
  current_kf = kf;
  // During frame frame_no - 1: the map of the new keyframe is current from the frame map_lag_frames later.
  requestLocalMap(frame_no - 1 + std::uint64_t(std::max(P.joint.map_lag_frames, 1)));
}

}  // namespace thermomap
