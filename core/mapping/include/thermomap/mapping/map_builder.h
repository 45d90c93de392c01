#pragma once
// Thermographic map from keyframes. Each keyframe brings its pose, its raw thermal frame and its depth
// points (camera frame). build() places the points in the world through their keyframe's *current*
// pose (updatePoses() after a pose-graph correction moves them), voxel-filters them, and gives every
// point a temperature fused over the keyframes that see it:
//  - occlusion: each view renders the map into a z-buffer (points splatted by their local spacing), so a
//    point hidden from the camera behind a nearer object (LiDAR/camera parallax) gets no sample from it;
//    samples next to a depth discontinuity (mixed pixels at silhouettes) are strongly down-weighted;
//  - weights: viewing angle (cos of incidence), distance, image sharpness (motion blur) and distance from
//    the image centre (vignetting);
//  - robust fusion: weighted mean, then a second pass drops samples far from it (outlier views).
// The views and the neighbourhoods run on MapParams::threads worker threads (results do not depend on the
// count); call from a worker. The fused map is cached until keyframes, poses or parameters change.
#include <cstdint>
#include <memory>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/radiometry.h"
#include "thermomap/io/calibration.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/map_types.h"
#include "thermomap/mapping/writers.h"

namespace thermomap {

struct MapParams {
  double voxel_m = 0.05;              // voxel filter size (<= 0: no filtering)
  double min_range_m = 0.4;           // depth points outside [min, max] range from their camera are dropped
  double max_range_m = 40.0;
  double view_max_range_m = 25.0;     // a keyframe gives samples to points at most this far
  double max_incidence_deg = 78.0;    // more grazing views give no sample
  double distance_scale_m = 8.0;      // distance weight 1 / (1 + (d / scale)^2)
  double occlusion_tolerance_m = 0.08;   // depth test margin (plus 2% of depth and the splat radius)
  double max_splat_m = 0.30;          // splat radius bounds in the z-buffer
  int zbuffer_downsample = 2;         // z-buffer resolution = image / this
  double image_border_px = 3.0;       // samples this close to the image border are dropped
  double silhouette_weight = 0.02;    // weight factor next to a depth discontinuity
  double outlier_k = 2.0;             // second pass: drop samples further than max(outlier_k, 3 sigma)
                                      // kelvin from the first-pass mean (<= 0: single pass)
  double smear_s = 0.03;              // image smear (microbolometer lag, ~3 time constants) checked for
                                      // silhouettes along the recent image motion; 0 = off
  int min_views = 2;                  // fewer views: no temperature (views = 0). A single view cannot be
                                      // checked against another: on full-resolution campus-loop such points
                                      // are 2% above 2 K, which lifts the map from 0.53% to 1.32% (target
                                      // 1%; docs/mapping.md). 1 keeps them, with views = 1
  bool require_clean_view = true;     // a point seen only across silhouettes gets no temperature
  bool weight_sharpness = true;
  bool weight_vignetting = true;
  int threads = 0;                    // worker threads (0 = one per hardware thread)
  // Emissivity and reflected temperature applied to each view's apparent temperature (off: emissivity 1,
  // the map holds apparent temperatures as the camera reports them).
  ObjectParameters object;
};

// Temperatures of query points with the views that gave them.
struct PointTemperatures {
  std::vector<float> temp_k;         // NaN where no view saw the point
  std::vector<std::uint16_t> views;  // number of views fused
};

class MapBuilder {
 public:
  MapBuilder(const PinholeRadTan& camera, const Radiometry& radiometry, const MapParams& params = {});
  explicit MapBuilder(const RigCalibration& calib, const MapParams& params = {});
  ~MapBuilder();
  MapBuilder(MapBuilder&&) noexcept;
  MapBuilder& operator=(MapBuilder&&) noexcept;

  void addKeyframe(const KeyframeData& kf);
  void addKeyframe(KeyframeData&& kf);
  // Loop closure / pose-graph corrections: new T_world_cam per keyframe id (unknown ids ignored).
  void updatePoses(const std::vector<std::pair<std::int64_t, SE3>>& poses);
  std::size_t keyframeCount() const;
  std::vector<TimedPose> keyframePoses() const;
  const MapParams& params() const;
  void setParams(const MapParams& p);

  // The map: world points (voxel-filtered) with fused temperatures and view counts.
  ThermoCloud build(const ProgressFn& progress = {}) const;
  // Same points, each anchored to the keyframe it came from (coordinates in that keyframe's camera frame),
  // grouped per keyframe, for the map store.
  std::vector<AnchoredPoints> buildAnchored(const ProgressFn& progress = {}) const;

  // Occlusion-aware temperatures of arbitrary world points (e.g. mesh vertices) with their normals
  // (unit, any orientation; empty = no incidence weighting). The occluders are the map's own points.
  PointTemperatures temperaturesAt(const std::vector<Eigen::Vector3f>& points_world,
                                   const std::vector<Eigen::Vector3f>& normals_world,
                                   const ProgressFn& progress = {}) const;

  // Voxel-filtered world points with PCA normals (oriented to the observing camera) and the local sample
  // spacing, before temperature assignment (shared by build() and the mesher).
  struct Geometry {
    std::vector<Eigen::Vector3f> xyz, normals;
    std::vector<float> spacing_m;       // local point spacing (splat radius)
    std::vector<float> planarity;       // 0..1, 1 = flat neighbourhood
    std::vector<Eigen::Vector3f> on_plane;  // position projected onto the local PCA plane (denoised)
    std::vector<Eigen::Vector3f> inward;  // at a surface boundary: unit vector into the surface, else zero
    std::vector<std::int32_t> anchor;   // index of the keyframe the point came from
    std::vector<std::uint16_t> support; // raw depth points merged into the voxel
  };
  Geometry geometry() const;

  // The fused map: geometry and the temperatures of its points, computed once and shared (no copy) by
  // build(), buildAnchored() and the mesher until keyframes, poses or parameters change.
  struct Fused {
    std::shared_ptr<const Geometry> geometry;
    PointTemperatures temperatures;  // per geometry point
  };
  std::shared_ptr<const Fused> fused(const ProgressFn& progress = {}) const;
  std::shared_ptr<const Geometry> sharedGeometry() const;

  // The keyframes as the builder holds them (current poses), read-only, for the volumetric mesher and the
  // texture atlas. Valid while the builder lives and is not changed.
  struct KeyframeView {
    std::int64_t id = 0;
    const SE3* T_world_cam = nullptr;
    const ThermalFrame* frame = nullptr;
    const std::vector<Eigen::Vector3f>* points_cam = nullptr;
    float sharpness = 0.f;  // mean |gradient| in kelvin per pixel (motion blur lowers it)
  };
  std::vector<KeyframeView> keyframeViews() const;
  const PinholeRadTan& camera() const;
  const Radiometry& radiometry() const;
  // Origin of the depth points' rays in the camera frame: the LiDAR's position (T_cam_lidar) when the builder
  // was made from a rig calibration, else the camera centre.
  Eigen::Vector3f rayOriginCam() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Builds a MapBuilder from a store (keyframes with frames, calibration). Throws InputError when the store has
// no calibration.
MapBuilder mapBuilderFromStore(const MapStore& store, const MapParams& params = {}, const ProgressFn& progress = {});

}  // namespace thermomap
