#pragma once
// A local LiDAR map for point-to-plane matching by nearest neighbour, as a plain scan-to-local-map ICP does it
// (KISS-ICP, Open3D's point-to-plane ICP with estimated normals; docs/tracking.md, session 8).
//
// The voxel-plane map (lidar_icp.h) keeps a voxel only where its points form one thin plane of 2-D extent
// (0.5 / 1.5 m voxels, <= 3 cm thick). That drops what a corridor's axis is seen by: door frames, recesses,
// edges and corners, and the floor and ceiling rings. Here the map is the recent sweeps downsampled to one
// point (the centroid) per voxel_m voxel, each with a normal from the PCA of its nearest `normal_max_nn`
// neighbours within `normal_radius_m`, and a query point is matched to its nearest map point within radius_m.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "thermomap/tracking/lidar_icp.h"

namespace thermomap {

struct NearestMapParams {
  double voxel_m = 0.25;          // downsampling of the map (the peer's 0.25 m)
  double normal_radius_m = 1.0;   // neighbourhood of a map point's normal ...
  int normal_max_nn = 20;         // ... at most this many nearest neighbours (the peer's KDTreeSearchParamHybrid)
  double radius_m = 0.3;          // a query point's nearest map point must be this close
};

class NearestPlaneMap : public PlaneMatcher {
 public:
  NearestPlaneMap(const CameraPoints& points, const NearestMapParams& params);
  std::size_t planes() const override { return pts_.size(); }
  bool match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos, Eigen::Vector3d& centre,
             Eigen::Vector3d& normal) const override;

  // A spatial hash of points in cells of `cell` metres; visits the 2x2x2 cells nearest a point, which hold every
  // point within cell / 2 of it.
  struct Grid {
    float cell = 1, inv = 1;
    std::unordered_map<std::int64_t, std::pair<std::uint32_t, std::uint32_t>> ranges;  // [begin, end) in order
    std::vector<std::uint32_t> order;
    void build(const std::vector<Eigen::Vector3f>& pts, float cell_m);
    template <class F>
    void near(const Eigen::Vector3f& p, F&& f) const;
  };

 private:
  NearestMapParams P_;
  std::vector<Eigen::Vector3f> pts_, nrm_;  // points with a normal only
  Grid grid_;
};

}  // namespace thermomap
