#pragma once
// Floors and ceilings from ring-to-ring planes (docs/tracking-joint.md, "Session 7").
//
// A 16-beam LiDAR sees a corridor's floor and ceiling only as a few rings, metres apart where they hit a
// horizontal surface at a grazing angle: no voxel of one sweep holds a plane there, and the rings are too far
// apart for ring-neighbour normals (joint_alignment.h, ringNormals). Fitted across all its rings at once, though,
// the floor is one large plane (rings ahead and behind, across the corridor's width), measured to a few
// millimetres in height and hundredths of a degree in tilt. These planes give the point-to-plane term what it
// lacked in a corridor: height, pitch and roll.
//
// The fit is a deterministic RANSAC (fixed sample sequence) over the points below (floor) or above (ceiling) the
// LiDAR that are the lowest (highest) of their column along the up axis, normals within max_tilt_deg of the
// LiDAR's up axis, refined by least squares on the inliers, and kept only with a 2-D extent in both in-plane
// directions, a small rms and next to nothing seen beyond it.
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/tracking/depth_sampler.h"

namespace thermomap {

struct RingPlaneParams {
  double min_height_m = 0.4;    // candidates at least this far below (floor) / above (ceiling) the LiDAR
  double max_range_m = 20.0;    // horizontal distance from the LiDAR
  double max_tilt_deg = 20.0;   // of the plane's normal from the LiDAR's up axis
  double inlier_m = 0.04;       // RANSAC inlier distance
  int iterations = 80;          // RANSAC samples
  int max_candidates = 3000;    // candidates scored per sample (evenly subsampled)
  int min_inliers = 60;
  double min_extent_m = 0.3;    // sd of the inliers along the plane's weaker in-plane axis
  double max_rms_m = 0.025;     // of the inliers' distances after the refit
  double column_m = 0.5;        // candidates: within column_band_m of their column's lowest (floor) / highest point
  double column_band_m = 0.1;
  double beyond_m = 0.1;        // points farther than this beyond the plane ...
  double max_beyond_ratio = 0.05;  // ... at most this fraction of its inliers
};

struct LargePlane {
  enum Kind { Floor = 0, Ceiling = 1 };
  Kind kind = Floor;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, pointing from the plane towards the LiDAR
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // mean of the inliers (a point on the plane)
  int inliers = 0;
  double rms_m = 0;
  double extent_m = 0;                                // sd along the weaker in-plane axis
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p - centre); }
};

// The floor and ceiling planes of `points` (any frame: `up` is the LiDAR's up axis and `origin` its position in
// that frame). Each found plane is returned (at most one of each kind); `labels`, when given, is index-aligned
// with `points`: the index of the returned plane a point is an inlier of, else -1.
std::vector<LargePlane> extractFloorCeiling(const CameraPoints& points, const Eigen::Vector3d& up,
                                            const Eigen::Vector3d& origin, const RingPlaneParams& params,
                                            std::vector<int>* labels = nullptr);

// Query points for the joint alignment's geometric term: up to `per_plane` inliers of each of the floor and
// ceiling of `points` (a sweep in the camera frame; T_cam_lidar gives the LiDAR's up axis and position), evenly
// spread, appended with the plane's normal and its LargePlane::Kind.
void appendPlaneQueryPoints(const CameraPoints& points, const SE3& T_cam_lidar, const RingPlaneParams& params,
                            int per_plane, std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals,
                            std::vector<int>& kinds);

// A plane moved by T (points p -> T p).
LargePlane transformPlane(const LargePlane& plane, const SE3& T);

}  // namespace thermomap
